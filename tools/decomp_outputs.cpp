/*
 * SPDX-License-Identifier: BSD-3-Clause
 *
 * pcl_astar_decomp's outputs: the labelled cloud (the input's fields and layout), the guards,
 * the JSON summary and the picture, checked before any work and written whole.
 */
#include "decomp.h"

#include <initializer_list>
#include <utility>

using namespace pcl::console;

namespace pcl_astar_decomp {

bool
prepareOutputs(const Options& o, Outputs& out)
{
  out.cloud = out.set.add("the output", o.output);
  if (!o.guards.empty())
    out.guards = out.set.add("-guards", o.guards);
  if (!o.json.empty())
    out.json = out.set.add("-json", o.json);
  if (!o.png.empty())
    out.png = out.set.add("-png", o.png);
  return out.set.prepare({o.input});
}

namespace {

std::string
jsonEscape(const std::string& s)
{
  std::string o;
  for (const char c : s) {
    switch (c) {
    case '"': o += "\\\""; break;
    case '\\': o += "\\\\"; break;
    case '\n': o += "\\n"; break;
    case '\t': o += "\\t"; break;
    default:
      if (static_cast<unsigned char>(c) < 0x20) {
        char buf[8];
        std::snprintf(buf, sizeof buf, "\\u%04x", c);
        o += buf;
      }
      else
        o += c;
    }
  }
  return o;
}

/** The packed rgb float of PCL's PointXYZRGB for label \a l's colour (as in the picture). */
float
rgbOf(std::uint32_t l)
{
  const auto c = pcl_astar::labelColour(l);
  const std::uint32_t packed = (static_cast<std::uint32_t>(c[0]) << 16) |
                               (static_cast<std::uint32_t>(c[1]) << 8) | c[2];
  float f;
  std::memcpy(&f, &packed, 4);
  return f;
}

bool
writeCloud(const Options& o, const Input& in, const Prepared& p, const Result& r,
           const std::string& path)
{
  pcl::PCDWriter writer;
  if (in.file.is_mesh && !o.colour_labels) {
    pcl::PointCloud<pcl::PointXYZLNormal> labelled;
    pcl::copyPointCloud(*p.cloud, labelled);
    for (std::size_t i = 0; i < labelled.size(); ++i)
      labelled[i].label = r.labels[i];
    labelled.is_dense = false;
    return writer.writeBinary(path, labelled) >= 0;
  }
  // A mesh's points with -colour label: x y z, then the fields below.
  pcl::PCLPointCloud2 mesh_points;
  if (in.file.is_mesh) {
    pcl::PointCloud<pcl::PointXYZ> xyz;
    pcl::copyPointCloud(*p.cloud, xyz);
    pcl::toPCLPointCloud2(xyz, mesh_points);
  }
  // The merged cloud is written a block at a time: at 10M points it would otherwise be held
  // whole twice (the normals and labels, then the merged records).
  std::vector<pcl::PCLPointField> extra;
  const char* names[] = {"normal_x", "normal_y", "normal_z", "label", "rgb"};
  const std::uint32_t fields = o.colour_labels ? 5 : 4, step = 4 * fields;
  for (std::uint32_t k = 0; k < fields; ++k) {
    pcl::PCLPointField f;
    f.name = names[k];
    f.offset = 4 * k;
    f.datatype = k == 3 ? pcl::PCLPointField::UINT32 : pcl::PCLPointField::FLOAT32;
    f.count = 1;
    extra.push_back(f);
  }
  auto fill = [&](std::size_t begin, std::size_t end, std::uint8_t* out) {
    for (std::size_t i = begin; i < end; ++i, out += step) {
      const auto& q = (*p.cloud)[i];
      const float n[3] = {q.normal_x, q.normal_y, q.normal_z};
      std::memcpy(out, n, 12);
      std::memcpy(out + 12, &r.labels[i], 4);
      if (o.colour_labels) {
        const float rgb = rgbOf(r.labels[i]);
        std::memcpy(out + 16, &rgb, 4);
      }
    }
  };
  return pcl_astar::io::writeMergedBinary(path, in.file.is_mesh ? mesh_points : in.file.blob,
                                          extra, step, fill, in.file.origin,
                                          in.file.orientation);
}

/** Every guard, guard i of label i + 1: the decomposition's, then those the labelling of a
 * subsampled cloud added. */
std::vector<Eigen::Vector3f>
allGuards(const Result& r)
{
  std::vector<Eigen::Vector3f> out;
  const auto guards = r.astar.getGuards(); // (held: a range over *getGuards() would dangle)
  for (const auto& g : *guards)
    out.push_back(g.getVector3fMap());
  for (const auto& g : r.label_report.added_guards)
    out.push_back(g.cast<float>());
  return out;
}

/** The guards, x y z label (label = component). */
bool
writeGuards(const Result& r, const std::string& path)
{
  pcl::PointCloud<pcl::PointXYZL> guards;
  const std::vector<Eigen::Vector3f> g = allGuards(r);
  for (std::size_t i = 0; i < g.size(); ++i) {
    pcl::PointXYZL q;
    q.getVector3fMap() = g[i];
    q.label = static_cast<std::uint32_t>(i + 1);
    guards.push_back(q);
  }
  return pcl::PCDWriter().writeBinary(path, guards) >= 0;
}

/** A JSON object of \a fields, each a name and its value as JSON text. */
std::string
jsonObject(std::initializer_list<std::pair<const char*, std::string>> fields)
{
  std::string s = "{";
  for (const auto& [name, value] : fields)
    s += (s.size() > 1 ? ", \"" : "\"") + std::string(name) + "\": " + value;
  return s + "}";
}

std::string
jsonBool(bool b)
{
  return b ? "true" : "false";
}

std::string
jsonNormalRecords(const Prepared& p)
{
  using std::to_string;
  const auto& v = p.view;
  const auto& n = p.orientation;
  const auto& c = p.sign_check;
  std::ostringstream js;
  js << "  \"viewpoint\": "
     << (p.normals == pcl_astar::NormalRule::Viewpoint || p.view_checked
             ? "[" + to_string(p.viewpoint[0]) + ", " + to_string(p.viewpoint[1]) + ", " +
                   to_string(p.viewpoint[2]) + "]"
             : std::string("null"))
     << ",\n"
     << "  \"single_view_check\": "
     << (p.view_checked ? jsonObject({{"facing", to_string(v.facing)},
                                      {"behind", to_string(v.behind)},
                                      {"concentration", to_string(v.concentration)},
                                      {"single_view", jsonBool(v.singleView())}})
                        : std::string("null"))
     << ",\n"
     << "  \"sign_check\": "
     << (p.sign_checked
             ? jsonObject({{"pairs", to_string(c.edges)},
                           {"given_disagreement", to_string(c.inputDisagreement())},
                           {"oriented_disagreement", to_string(c.disagreement())},
                           {"mixed", jsonBool(p.reason == pcl_astar::NormalReason::MixedSigns)},
                           {"seconds", to_string(p.sign_check_seconds)}})
             : std::string("null"))
     << ",\n"
     << "  \"normal_orientation\": "
     << (p.mst_ran ? jsonObject({{"points", to_string(n.points)},
                                 {"parts", to_string(n.components)},
                                 {"flipped", to_string(n.flipped)},
                                 {"repaired", to_string(n.repaired)},
                                 {"noise", to_string(n.noise)},
                                 {"disagreement", to_string(n.disagreement())},
                                 {"weakest_sign_vote", to_string(n.weakest_sign_vote)},
                                 {"confidence", to_string(n.confidence())},
                                 {"trustworthy", jsonBool(n.trustworthy())}})
                   : std::string("null"))
     << ",\n";
  return js.str();
}

/** The summary: inputs, the normal rule and its evidence, epsilon, guards, bound, timings. */
/** The JSON's guard count, both lower bounds and what each bounds, and the refinement's counts. */
std::string
jsonGuardsAndBounds(const Result& r)
{
  const auto& stats = r.astar.getStatistics();
  std::ostringstream js;
  js << "  \"lower_bound_is_for\": \"full coverage\",\n"
     << "  \"lower_bound_kind\": \"witnesses with disjoint visible sets under the visibility "
        "model (Lien 2007, Section 7): an estimate, not a proof, and never an optimum\",\n"
     << "  \"guards_placed\": " << stats.guards_placed << ",\n"
     << "  \"pool_candidates\": " << stats.pool << ",\n"
     << "  \"pool_candidates_scored\": " << stats.pool_scored << ",\n"
     << "  \"pool_bound\": " << stats.pool_bound << ",\n"
     << "  \"pool_bound_kind\": \"no cover drawn from the refinement's candidates (the loop's "
        "guards and the pool) has fewer guards, under the visibility model; not a bound over "
        "every location in the shape\",\n"
     << "  \"cover_bound\": " << stats.cover_bound << ",\n"
     << "  \"cover_bound_kind\": \"-refine exact only (0 otherwise): the integer program's bound "
        "(linear relaxation and branching) on any cover drawn from the same pool, at least "
        "pool_bound; relative to the pool like it, not to every location in the shape\",\n"
     << "  \"cover_optimal\": " << (stats.cover_optimal ? "true" : "false") << ",\n"
     << "  \"guards\": " << r.components.size() + r.label_report.added_guards.size() << ",\n"
     << "  \"lower_bound\": " << r.astar.getLowerBound() << ",\n";
  return js.str();
}

/** The JSON's "subsample" record: how the subsample was chosen and how each point was
 * labelled (null when every point was decomposed). */
std::string
jsonSubsample(const Options& o, const Prepared& p, const Result& r)
{
  if (!p.subsampled())
    return "null";
  const auto& rep = r.label_report;
  std::ostringstream js;
  const auto& in = o.prep;
  js << "{\"voxel\": " << pcl_astar::tools::exactNumber(in.voxel) << ", \"max_points\": " << in.max_points
     << ", \"rule\": \""
     << (in.voxel > 0.0 ? "voxel" : in.subsample == pcl::StarSubsampleRule::Random ? "random" : "spread") << "\""
     << ", \"labelled_by_guard\": " << rep.by_guard << ", \"guards_added\": "
     << rep.added_guards.size() << ", \"labelled_by_added_guard\": " << rep.by_added_guard
     << ", \"labelled_by_neighbour\": " << rep.fallback << "}";
  return js.str();
}

/** The JSON's "outliers" record: what the search for isolated points found (null with
 * -outliers off). */
std::string
jsonOutliers(const Options& o, const Prepared& p)
{
  if (!p.outliers_checked)
    return "null";
  const auto& r = p.outlier_report;
  using std::to_string;
  return jsonObject({{"examined", jsonBool(r.ran)},
                     {"positions", to_string(r.positions)},
                     {"found", to_string(r.found)},
                     {"sparse", to_string(r.sparse)},
                     {"off_surface", to_string(r.off_surface)},
                     {"rule", "\"" + jsonEscape(pcl_astar::OutlierReport::rule(o.prep.outlier)) + "\""},
                     {"seconds", to_string(r.seconds)}});
}

/** The JSON's epsilon fields (null where disc visibility, which uses no epsilon, ran alone). */
std::string
jsonEpsilon(const Options& o, const Result& r)
{
  const auto& astar = r.astar;
  const bool eps_used = astar.usesEpsilon();
  const double eps = astar.getEpsilon();
  const auto eps_field = [eps_used](double v) {
    std::ostringstream f;
    f << std::setprecision(10) << v;
    return eps_used ? f.str() : std::string("null");
  };
  const bool paper = o.dec.epsilon_rule == pcl_astar::EpsilonRule::Paper;
  std::ostringstream js;
  js << "  \"epsilon_used\": " << (eps_used ? "true" : "false") << ",\n"
     << "  \"epsilon_radians\": " << eps_field(eps) << ",\n"
     << "  \"epsilon_degrees\": " << eps_field(eps * 180.0 / M_PI) << ",\n"
     << "  \"epsilon_estimated\": " << (eps_used && o.dec.auto_epsilon ? "true" : "false") << ",\n"
     << "  \"epsilon_rule\": "
     << (eps_used ? "\"" + std::string(o.dec.auto_epsilon ? pcl_astar::core::toString(o.dec.epsilon_rule) : "fixed") + "\""
                  : std::string("null"))
     << ",\n"
     << "  \"epsilon_paper_literal_degrees\": "
     << (eps_used && o.dec.auto_epsilon && paper && !r.eps_fallback
             ? std::to_string(astar.getEpsilonEstimate().literal_max * 180.0 / M_PI)
             : std::string("null"))
     << ",\n";
  return js.str();
}

/** The JSON's counts: "points", "valid_points", "invalid_points", "outlier_points" and
 * "labelled_points" of the whole input (every point is labelled, also when a subsample was decomposed), then
 * "decomposed_points" and "decomposed_valid_points"; "covered_points" and "coverage" (written
 * later) are of the decomposed valid points. */
std::string
jsonCounts(const Prepared& p, const Result& r)
{
  const std::size_t invalid =
      p.subsampled() ? r.label_report.invalid : r.astar.getNumInvalidPoints();
  const std::size_t outliers = p.outliers.size();
  const auto labelled = static_cast<std::size_t>(
      std::count_if(r.labels.begin(), r.labels.end(), [](std::uint32_t l) { return l > 0; }));
  std::ostringstream js;
  js << "  \"points\": " << p.cloud->size() << ",\n"
     << "  \"valid_points\": " << p.cloud->size() - invalid - outliers << ",\n"
     << "  \"invalid_points\": " << invalid << ",\n"
     << "  \"outlier_points\": " << outliers << ",\n"
     << "  \"labelled_points\": " << labelled << ",\n"
     << "  \"decomposed_points\": " << p.work->size() << ",\n"
     << "  \"decomposed_valid_points\": " << r.astar.getNumValidPoints() << ",\n";
  return js.str();
}

/** The JSON's "parameters" object: the decomposition's options as given. */
std::string
jsonParameters(const Options& o)
{
  using pcl_astar::core::toString;
  const auto& d = o.dec;
  const auto yes = [](bool b) { return b ? "true" : "false"; };
  std::ostringstream js;
  js << std::setprecision(10);
  js << "  \"parameters\": {\"visibility\": \"" << toString(d.visibility)
     << "\", \"coherence_sweeps\": " << d.coherence_sweeps << ", \"piece_guards\": " << d.piece_guards
     << ", \"seed_order\": \"" << toString(d.seed_order) << "\", \"inside_test\": " << yes(d.inside_test)
     << ", \"undecided\": \"" << (d.keep_undecided_guards ? "keep" : "drop") << "\""
     << ", \"coarse_candidates\": " << yes(d.coarse_candidates) << ", \"start\": \""
     << toString(d.start) << "\", \"refine\": \"" << toString(d.refinement)
     << "\", \"pool\": " << d.pool_size << ", \"refine_seconds\": " << d.refine_seconds
     << ", \"exact_nodes\": " << d.exact_nodes << ", \"expand\": \"" << toString(d.expansion)
     << "\", \"c\": " << d.c << ", \"coverage\": " << d.coverage << ", \"seed\": " << d.seed
     << ", \"threads\": " << d.threads << ", \"box_tree\": "
     << yes(d.method == pcl_astar::core::QueryMethod::BoxTree) << ", \"leaf\": " << d.leaf_size
     << ", \"pull\": " << d.candidate_pull << ", \"lower_bound_samples\": " << d.lower_bound_samples
     << "},\n";
  return js.str();
}

bool
writeJson(const Options& o, const Input& in, const Prepared& p, const Result& r,
          const std::string& path)
{
  const auto& astar = r.astar;
  const auto& stats = astar.getStatistics();
  std::ofstream js(path);
  js << std::setprecision(10);
  js << "{\n"
     << "  \"input\": \"" << jsonEscape(o.input) << "\",\n"
     << "  \"input_kind\": \"" << (in.file.is_mesh ? "mesh" : "cloud") << "\",\n"
     << "  \"output\": \"" << jsonEscape(o.output) << "\",\n"
     << jsonCounts(p, r)
     << "  \"dimension\": " << p.dim << ",\n"
     << "  \"normals\": \"" << pcl_astar::toString(p.normals) << "\",\n"
     << "  \"normal_rule_reason\": \"" << jsonEscape(p.reason_text) << "\",\n"
     << "  \"normal_source\": \"" << jsonEscape(p.estimating ? "estimated" : in.file.normal_source)
     << "\",\n"
     << jsonNormalRecords(p)
     << "  \"subsample\": " << jsonSubsample(o, p, r) << ",\n"
     << "  \"outliers\": " << jsonOutliers(o, p) << ",\n"
     << "  \"orientation_score\": " << astar.getOrientationScore() << ",\n"
     << jsonEpsilon(o, r)
     << jsonGuardsAndBounds(r)
     << "  \"coverage\": " << astar.getCoverageReached() << ",\n"
     << "  \"covered_points\": " << stats.covered << ",\n"
     << "  \"unguardable_seeds\": " << stats.unguardable << ",\n"
     << "  \"visibility\": \"" << pcl_astar::core::toString(o.dec.visibility) << "\",\n"
     << "  \"inside_test_ran\": " << (stats.inside_test_ran ? "true" : "false") << ",\n"
     << "  \"guards_inside\": " << stats.guards_inside << ",\n"
     << "  \"guards_outside\": " << stats.guards_outside << ",\n"
     << "  \"guards_undecided\": " << stats.guards_undecided << ",\n"
     << "  \"guards_relocated_inside\": " << stats.relocated << ",\n"
     << "  \"guards_for_pieces\": " << stats.piece_guards << ",\n"
     << "  \"uncovered_undecided\": " << stats.uncovered_undecided << ",\n"
     << "  \"moves_refused_outside\": " << stats.refused_outside << ",\n"
     << "  \"relabelled\": " << stats.relabelled << ",\n"
     << "  \"coherence\": " << (stats.coherence >= 0.0 ? std::to_string(stats.coherence) : std::string("null")) << ",\n"
     << jsonParameters(o)
     << "  \"seed\": " << o.dec.seed << ",\n"
     << "  \"queries\": " << stats.queries << ",\n"
     << "  \"coarse_queries\": " << stats.coarse_queries << ",\n"
     << "  \"kernels\": " << stats.kernels << ",\n"
     << "  \"kernel_failures\": " << stats.kernel_failures << ",\n"
     << "  \"seconds\": {\"load\": " << in.seconds << ", \"epsilon\": "
     << astar.getEpsilonSeconds() << ", \"guards\": " << stats.seconds_guards
     << ", \"refine\": " << stats.seconds_refine << ", \"coherence\": " << stats.seconds_assign
     << ", \"lower_bound\": " << stats.seconds_lower_bound << ", \"total\": " << r.seconds
     << ", \"subsample\": " << p.subsample_seconds << ", \"sign_check\": " << p.sign_check_seconds
     << ", \"normals\": " << p.normals_seconds << ", \"normal_transfer\": " << p.transfer_seconds
     << ", \"labelling\": " << (p.subsampled() ? r.label_report.seconds : 0.0)
     << ", \"outliers\": " << p.outlier_report.seconds << "}\n"
     << "}\n";
  js.close();
  return static_cast<bool>(js);
}

/** Components in colours, guards as ringed markers, four views. */
bool
writePng(const Prepared& p, const Result& r, const std::string& path, std::string& error)
{
  std::vector<pcl_astar::tools::RenderPoint> pts;
  const std::size_t step = pcl_astar::tools::drawStep(p.cloud->size());
  pts.reserve(p.cloud->size() / step + 1);
  for (std::size_t i = 0; i < p.cloud->size(); i += step) {
    const auto& q = (*p.cloud)[i];
    if (!std::isfinite(q.x) || !std::isfinite(q.y) || !std::isfinite(q.z))
      continue;
    const auto c = pcl_astar::labelColour(r.labels[i]);
    pts.push_back({q.x, q.y, q.z, q.normal_x, q.normal_y, q.normal_z, c[0], c[1], c[2]});
  }
  std::vector<pcl_astar::tools::RenderGuard> gs;
  const std::vector<Eigen::Vector3f> g = allGuards(r);
  for (std::size_t i = 0; i < g.size(); ++i) {
    const auto c = pcl_astar::labelColour(static_cast<std::uint32_t>(i + 1));
    gs.push_back({g[i].x(), g[i].y(), g[i].z(), c[0], c[1], c[2]});
  }
  return pcl_astar::tools::renderDecomposition(pts, gs).writePng(path, error);
}

/** What the labelled cloud does to the input's own fields: a label field is replaced; colours
 * are kept, and pcl_viewer shows them rather than the components, unless -colour label. */
/** Whether the PLY header of \a path gives its vertices colours (red, green, blue). */
bool
plyHasVertexColours(const std::string& path)
{
  std::ifstream f(path, std::ios::binary);
  std::string line;
  bool vertex = false;
  for (int n = 0; n < 1000 && std::getline(f, line) && line.rfind("end_header", 0) != 0; ++n) {
    std::istringstream words(line);
    std::string key, type, name;
    words >> key;
    if (key == "element") {
      words >> name;
      vertex = name == "vertex";
    }
    else if (key == "property" && vertex && words >> type >> name &&
             (name == "red" || name == "diffuse_red"))
      return true;
  }
  return false;
}

void
noteFields(const Options& o, const Input& in)
{
  if (in.file.is_mesh) {
    if (pcl_astar::io::lowerExtension(o.input) == "ply" && plyHasVertexColours(o.input))
      print_info("The mesh's vertex colours are not carried to %s (x y z, normals, label)%s.\n",
                 o.output.c_str(),
                 o.colour_labels ? "; its rgb holds the components' colours (-colour label)"
                                 : "; -colour label writes the components' colours as rgb");
    return;
  }
  if (pcl_astar::io::hasField(in.file.blob, "label"))
    print_info("The input's own label field is replaced by the component labels in %s.\n",
               o.output.c_str());
  const bool rgb = pcl_astar::io::hasField(in.file.blob, "rgb") ||
                   pcl_astar::io::hasField(in.file.blob, "rgba");
  if (rgb && o.colour_labels)
    print_info("Its colours (rgb) are replaced by the components' colours (-colour label).\n");
  else if (rgb)
    print_info("%s keeps the input's colours (rgb), which pcl_viewer shows instead of the "
               "components: -colour label writes the components' colours into rgb.\n",
               o.output.c_str());
}
} // namespace

bool
writeOutputs(const Options& o, const Input& in, const Prepared& p, const Result& r, Outputs& out)
{
  noteFields(o, in);
  try {
    if (!writeCloud(o, in, p, r, out.set.tempPath(out.cloud))) {
      print_error("Failed to write %s.\n", o.output.c_str());
      return false;
    }
    if (out.guards != Outputs::kNone && !writeGuards(r, out.set.tempPath(out.guards))) {
      print_error("Failed to write %s.\n", o.guards.c_str());
      return false;
    }
    if (out.json != Outputs::kNone && !writeJson(o, in, p, r, out.set.tempPath(out.json))) {
      print_error("Failed to write %s.\n", o.json.c_str());
      return false;
    }
  }
  catch (const std::exception& e) {
    print_error("Failed to write the outputs: %s\n", e.what());
    return false;
  }
  std::string error;
  if (out.png != Outputs::kNone && !writePng(p, r, out.set.tempPath(out.png), error)) {
    print_error("Failed to write %s: %s\n", o.png.c_str(), error.c_str());
    return false;
  }
  if (!out.set.commitAll())
    return false;
  print_info("Wrote %s%s%s%s\n", o.output.c_str(), o.guards.empty() ? "" : (", " + o.guards).c_str(),
             o.json.empty() ? "" : (", " + o.json).c_str(),
             o.png.empty() ? "" : (", " + o.png).c_str());
  return true;
}

} // namespace pcl_astar_decomp
