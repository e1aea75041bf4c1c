/*
 * SPDX-License-Identifier: BSD-3-Clause
 *
 * prepareInput(): the normal rule, the checks of what can be estimated, the dimension, the
 * subsample, the estimation or orientation of the normals, their transfer to every point, and
 * the single view, in that order (docs/normals.md).
 */
#include <pcl_astar/prepare_input.h>

#include "input_outliers.h"

#include <pcl_astar/core/threads.h>
#include <pcl_astar/normal_transfer.h>
#include <pcl_astar/outward_normal_estimation.h>
#include <pcl_astar/pcl_adaptor.h>

#include <pcl/console/print.h>
#include <pcl/features/normal_3d_omp.h>

#include <algorithm>
#include <array>
#include <chrono>
#include <cmath>
#include <cstdarg>
#include <cstdio>

namespace pcl_astar {

namespace {
constexpr const char* kNormalRuleNames[] = {"auto",     "keep",    "flip",
                                            "orient",   "estimate", "viewpoint"};

using Clock = std::chrono::steady_clock;
using Cloud = pcl::PointCloud<pcl::PointNormal>;

/** Given signs are mixed when orienting them removes at least this fraction of all neighbour
 * pairs' disagreement (and most of it). */
constexpr double kMixedSignMargin = 0.001;

double
since(Clock::time_point t)
{
  return std::chrono::duration<double>(Clock::now() - t).count();
}

/** printf into a string, for InputError. */
std::string
format(const char* fmt, ...)
{
  char buf[1024];
  va_list args;
  va_start(args, fmt);
  std::vsnprintf(buf, sizeof buf, fmt, args);
  va_end(args);
  return buf;
}

std::string
pointText(const Eigen::Vector3f& v)
{
  return format("(%g, %g, %g)", v[0], v[1], v[2]);
}

bool
finite(const pcl::PointNormal& q)
{
  return std::isfinite(q.x) && std::isfinite(q.y) && std::isfinite(q.z);
}

void
flipAll(Cloud& cloud)
{
  for (auto& p : cloud) {
    p.normal_x = -p.normal_x;
    p.normal_y = -p.normal_y;
    p.normal_z = -p.normal_z;
  }
}

/** NormalRule::Flip: all reversed, unless they then look inward (they were outward as given:
 * the flip would be decomposed inside out). */
void
flipRequested(const InputCloud& in, PreparedInput& p)
{
  // The score is linear in the normals: reversed, it is the given normals' score negated.
  const double score = -orientationScore(toCloudArrays(*p.cloud, *p.cloud, nullptr, 3));
  if (score < kInwardScore)
    throw InputError(format("The normals of %s look inward once flipped (orientation score "
                            "%.2f): they point outward as given. Leave out -normals flip, or "
                            "use -normals orient to have their signs made consistent and "
                            "outward.",
                            in.name.c_str(), score));
  flipAll(*p.cloud);
  pcl::console::print_info("Normals flipped (-normals flip).\n");
}

/** NormalRule::Auto becomes a rule: keep given normals (checkGivenSigns may still orient or
 * flip them); without normals, viewpoint when a sensor is given, for organized clouds and for
 * clouds with a VIEWPOINT, else estimate. */
void
chooseNormalRule(const InputCloud& in, const InputOptions& o, PreparedInput& p)
{
  p.normals = o.normals;
  if (!in.has_normals && p.normals != NormalRule::Auto && p.normals != NormalRule::Estimate &&
      p.normals != NormalRule::Viewpoint)
    throw InputError(format("Input %s has no normals (normal_x normal_y normal_z), so -normals "
                            "%s cannot apply: use -normals estimate (the default without "
                            "normals) or viewpoint.",
                            in.name.c_str(), toString(p.normals)));
  p.auto_normals = p.normals == NormalRule::Auto;
  const bool pose_given = !isDefaultSensorPose(in.origin, in.orientation);
  p.viewpoint = o.given_viewpoint ? o.viewpoint : Eigen::Vector3f(in.origin.head<3>());
  p.reason = p.auto_normals ? NormalReason::Default : NormalReason::Requested;
  p.reason_text = p.auto_normals ? "default" : std::string("-normals ") + toString(p.normals);
  if (p.auto_normals) {
    if (in.has_normals) {
      p.normals = NormalRule::Keep;
      if (o.given_viewpoint)
        pcl::console::print_info("%s has normals: they are kept (their signs checked), not "
                                 "turned toward -viewpoint %s; give -normals viewpoint for "
                                 "that.\n",
                                 in.name.c_str(), pointText(o.viewpoint).c_str());
    }
    else if (o.given_viewpoint) {
      p.normals = NormalRule::Viewpoint;
      p.reason = NormalReason::ViewpointGiven;
      p.reason_text = "-viewpoint given";
    }
    else if (in.organized || pose_given) {
      p.normals = NormalRule::Viewpoint;
      p.reason = in.organized ? NormalReason::Organized : NormalReason::SensorPose;
      p.reason_text = in.organized ? "an organized cloud: one view from its sensor"
                                   : "the cloud's VIEWPOINT is set: one view from there";
    }
    else {
      p.normals = NormalRule::Estimate;
      p.reason = NormalReason::NoNormals;
    }
    if (!in.has_normals)
      pcl::console::print_info(
          "%s has no normals: estimating them (PCA over %d neighbours) and %s.\n", in.name.c_str(),
          o.normal_k,
          p.normals == NormalRule::Viewpoint
              ? ("turning them toward the sensor at " + pointText(p.viewpoint) + " (" +
                 p.reason_text + ")")
                    .c_str()
              : "orienting them outward");
  }
  if (p.normals == NormalRule::Flip)
    flipRequested(in, p);
  p.estimating = p.normals == NormalRule::Estimate ||
                 (p.normals == NormalRule::Viewpoint && !in.has_normals);
}

/** Estimation needs distinct points. */
void
checkEstimable(const InputCloud& in, const PreparedInput& p)
{
  if (!p.estimating)
    return;
  const pcl::PointNormal* first = nullptr;
  bool distinct = false;
  std::size_t finite_points = 0;
  for (const auto& q : *p.cloud) {
    if (!finite(q))
      continue;
    ++finite_points;
    if (!first)
      first = &q;
    else if (q.x != first->x || q.y != first->y || q.z != first->z)
      distinct = true;
  }
  if (!distinct && finite_points > 0)
    throw InputError(format("All %zu finite points of %s are at one position: no normal can be "
                            "estimated (a normal needs at least 3 distinct, non-collinear "
                            "neighbours).",
                            finite_points, in.name.c_str()));
}

/** How far the cloud is from a plane z = const: the spread of z against the extent in x and
 * y, and the largest |normal_z| of the given normals. */
struct Flatness {
  float z_min = HUGE_VALF, z_max = -HUGE_VALF, extent = 0.f, normal_z = 0.f;

  /** Within float rounding of one plane: z spreads over at most 1e-5 of the extent in x and y
   * (an outline at z = 0 with one point at z = 1e-6 is planar), and the given normals lie in
   * it (|normal_z| at most 1e-4). */
  bool
  planar(bool normals_given) const
  {
    return z_max - z_min <= kPlanarTolerance * extent &&
           (!normals_given || normal_z <= kPlanarNormalZ);
  }
  static constexpr float kPlanarTolerance = 1e-5f;
  static constexpr float kPlanarNormalZ = 1e-4f;
};

Flatness
flatnessOf(const Cloud& cloud)
{
  Flatness f;
  float x0 = HUGE_VALF, x1 = -HUGE_VALF, y0 = HUGE_VALF, y1 = -HUGE_VALF;
  for (const auto& q : cloud)
    if (finite(q)) {
      x0 = std::min(x0, q.x);
      x1 = std::max(x1, q.x);
      y0 = std::min(y0, q.y);
      y1 = std::max(y1, q.y);
      f.z_min = std::min(f.z_min, q.z);
      f.z_max = std::max(f.z_max, q.z);
      if (std::isfinite(q.normal_z))
        f.normal_z = std::max(f.normal_z, std::abs(q.normal_z));
    }
  if (x1 >= x0)
    f.extent = std::hypot(x1 - x0, y1 - y0);
  return f;
}

/** Dimension 0 (auto): 2 when the points lie in one plane z = const (and the given normals in
 * it), within float rounding relative to the extent; -dim 2 refuses a cloud that does not. */
void
chooseDimension(const InputCloud& in, const InputOptions& o, PreparedInput& p)
{
  p.dim = o.dim == 2 ? 2 : 3;
  if (o.dim == 3)
    return;
  const Flatness f = flatnessOf(*p.cloud);
  const bool planar = f.z_max >= f.z_min && f.planar(!p.estimating);
  if (o.dim == 2 && !planar)
    throw InputError(format(
        "-dim 2 decomposes a planar outline, but %s is not one: its z spans [%g, %g] over an "
        "extent of %g in x and y%s. Its projection on the xy plane would be decomposed instead. "
        "Leave -dim out (auto) or use -dim 3.",
        in.name.c_str(), f.z_min, f.z_max, f.extent,
        !p.estimating && f.normal_z > Flatness::kPlanarNormalZ
            ? format(", and its normals leave the plane (|normal_z| up to %g)", f.normal_z).c_str()
            : ""));
  if (o.dim == 0 && planar) {
    p.dim = 2;
    const std::string within =
        f.z_max == f.z_min ? "" : format(" within %g", 0.5 * (f.z_max - f.z_min));
    pcl::console::print_info("All points have z = %g%s%s: decomposing in 2D (-dim 3 to "
                             "override).\n",
                             0.5 * (f.z_min + f.z_max), within.c_str(),
                             p.estimating ? "" : " and normals in the xy plane");
  }
  if (p.estimating && p.dim == 2)
    throw InputError("Normals cannot be estimated for a 2D (planar) cloud: give 2D outward "
                     "normals (normal_x normal_y), or use -dim 3 for a curved 3D surface.");
}

/** Given normals that look inward are never decomposed as they are: refused with
 * NormalRule::Keep (NormalRule::Auto decides after the subsample, checkGivenSigns). */
void
checkInward(const InputCloud& in, PreparedInput& p)
{
  if (p.normals != NormalRule::Keep || p.auto_normals)
    return;
  const CloudArrays arrays = toCloudArrays(*p.cloud, *p.cloud, nullptr, p.dim);
  const double score = orientationScore(arrays);
  if (score < kInwardScore)
    throw InputError(format("The normals of %s look inward (orientation score %.2f; outward "
                            "normals of closed shapes score +0.3 to +0.85): the method needs "
                            "outward normals. Use -normals flip (all reversed), orient (made "
                            "consistent and outward) or viewpoint (toward the sensor, for a "
                            "single view).",
                            in.name.c_str(), score));
}

/** The sign check of given normals under NormalRule::Auto, on the points to decompose: the
 * neighbour pairs whose normals disagree as given and after orienting them (orientNormals on
 * a copy). */
OrientationReport
signCheck(const InputOptions& o, const PreparedInput& p)
{
  const std::size_t n = p.work->size();
  const int d = p.dim;
  std::vector<float> pos(d * n), nrm(d * n);
  for (std::size_t i = 0; i < n; ++i) {
    const auto& q = (*p.work)[i];
    const float a[3] = {q.x, q.y, q.z}, b[3] = {q.normal_x, q.normal_y, q.normal_z};
    for (int j = 0; j < d; ++j) {
      pos[d * i + j] = a[j];
      nrm[d * i + j] = b[j];
    }
  }
  OrientationOptions options;
  options.threads = o.threads;
  return orientNormals(pos, nrm, d, options);
}

/** Whether the given signs were mixed: orienting them removes most of their neighbour pairs'
 * disagreement, and at least 0.1% of all pairs (clean meshes' normals disagree on under 0.05%
 * of their pairs, and orienting them changes nothing). */
bool
signsMixed(const OrientationReport& check)
{
  const double given = check.inputDisagreement(), oriented = check.disagreement();
  return given >= oriented + kMixedSignMargin && given >= 2.0 * oriented;
}

/** Given normals (nothing estimated): the warning that many points coincide, which the
 * normal estimation gives otherwise (at least a tenth of the points repeat a position). */
void
warnDuplicatePositions(const PreparedInput& p)
{
  if (p.estimating || p.normals == NormalRule::Orient)
    return;
  std::vector<std::array<float, 3>> at;
  at.reserve(p.work->size());
  for (const auto& q : *p.work)
    if (finite(q))
      at.push_back({q.x, q.y, q.z});
  std::sort(at.begin(), at.end());
  const std::size_t distinct =
      static_cast<std::size_t>(std::unique(at.begin(), at.end()) - at.begin());
  if (10 * (at.size() - distinct) >= at.size() && !at.empty())
    pcl::console::print_warn("Only %zu distinct positions among %zu points: many points coincide "
                             "(repeated points, or coordinates so far from the origin that "
                             "float32 rounds them together; subtract an offset before storing "
                             "them as floats). Each position is decomposed once; its copies "
                             "take its label.\n",
                             distinct, at.size());
}

/** NormalRule::Auto with given normals: signs that disagree with each other (PCA normals left
 * unoriented, as MLS writes them, or turned toward one point, as pcl_normal_estimation does
 * toward the origin) are oriented; signs that agree are kept, or, when they look inward both to
 * the orientation's outward vote and by the orientation score, all flipped (or oriented, when
 * the orientation disagrees less and does not simply reverse them all). */
void
checkGivenSigns(PreparedInput& p, const InputOptions& o)
{
  if (p.normals != NormalRule::Keep || !p.auto_normals)
    return;
  const auto t0 = Clock::now();
  p.sign_check = signCheck(o, p);
  p.sign_checked = true;
  p.sign_check_seconds = since(t0);
  const OrientationReport& c = p.sign_check;
  const double score = orientationScore(toCloudArrays(*p.cloud, *p.cloud, nullptr, p.dim));
  const double outward_votes_against =
      c.points ? static_cast<double>(c.flipped) / static_cast<double>(c.points) : 0.0;
  const bool inward = score < kInwardScore && outward_votes_against >= 0.5;
  // Normals that are to change anyway take the orientation's signs rather than all reversed
  // when it agrees better and differs from the reversal somewhere (PCA normals toward the
  // origin inside a nearly convex shape: all inward but at its base).
  const bool orient_beats_flip =
      inward && c.inputDisagreement() > 2.0 * c.disagreement() && c.flipped < c.points;
  if (signsMixed(c) || orient_beats_flip) {
    p.normals = NormalRule::Orient;
    p.reason = NormalReason::MixedSigns;
    p.reason_text = format("the given normals' signs disagreed on %.1f%% of neighbour pairs, "
                           "%.1f%% once oriented",
                           100.0 * c.inputDisagreement(), 100.0 * c.disagreement());
    pcl::console::print_info(
        "The signs of the given normals disagree with each other on %.1f%% of neighbour pairs "
        "(%.1f%% once oriented), as PCA normals have when left unoriented or turned toward one "
        "point (pcl_normal_estimation turns them toward the origin): orienting them, as "
        "-normals orient does. Give -normals keep to decompose them as they are.\n",
        100.0 * c.inputDisagreement(), 100.0 * c.disagreement());
    return;
  }
  if (!inward)
    return;
  flipAll(*p.cloud);
  if (p.work != p.cloud)
    flipAll(*p.work);
  p.normals = NormalRule::Flip;
  p.reason = NormalReason::LookedInward;
  p.reason_text = "the given normals looked inward (orientation score " +
                  std::to_string(score).substr(0, 5) + ")";
  pcl::console::print_info("The given normals look inward (orientation score %.2f, and the "
                           "orientation's outward vote reverses %.0f%% of them): all flipped. "
                           "Give -normals keep to refuse such normals.\n",
                           score, 100.0 * outward_votes_against);
}

/** A voxel or max_points: the points to decompose (every point is labelled afterwards). */
void
subsampleInput(const InputOptions& o, PreparedInput& p)
{
  p.work = p.cloud;
  std::size_t finite_points = 0;
  for (const auto& q : *p.cloud)
    finite_points += finite(q);
  finite_points -= p.outliers.size(); // (outliers are finite)
  const std::size_t max_points = o.voxel > 0.0 ? 0 : o.max_points; // the voxels choose
  if (!(o.voxel > 0.0 || (max_points > 0 && finite_points > max_points))) {
    if (!p.outliers.empty())
      detail::keepInliers(p);
    return;
  }
  const auto t0 = Clock::now();
  pcl::StarSubsample<pcl::PointNormal> sub;
  sub.setInputCloud(p.cloud);
  if (!p.outliers.empty())
    sub.setIndices(detail::inlierIndices(p));
  sub.setVoxelSize(o.voxel);
  sub.setMaxPoints(max_points);
  sub.setSeed(o.seed);
  sub.setRule(o.subsample);
  p.work.reset(new Cloud);
  const auto level = pcl::console::getVerbosityLevel(); // the reason is thrown, naming the flag
  pcl::console::setVerbosityLevel(pcl::console::L_ALWAYS);
  sub.filter(*p.work);
  pcl::console::setVerbosityLevel(level);
  if (!sub.getError().empty())
    throw InputError("-" + sub.getError());
  p.subsample_taken = true;
  p.subsample_seconds = since(t0);
  const char* rule = o.subsample == pcl::StarSubsampleRule::Random ? "random" : "spread";
  pcl::console::print_info(
      "Decomposing a subsample of %zu of the %zu points (%s), in %.3f s; every point is "
      "labelled afterwards.\n",
      p.work->size(), p.cloud->size(),
      o.voxel > 0.0 ? format("one per voxel of %g", o.voxel).c_str()
      : max_points == InputOptions::kDefaultMaxPoints
          ? format("-max-points %zu by default, -subsample %s; -max-points 0 decomposes every "
                   "point",
                   max_points, rule)
                .c_str()
          : format("-max-points %zu, -subsample %s", max_points, rule).c_str(),
      p.subsample_seconds);
  if (p.work->size() < 10)
    throw InputError(format("The subsample has only %zu points: use %s.", p.work->size(),
                            o.voxel > 0.0 ? "a smaller -voxel" : "a larger -max-points"));
}

void
progress(const InputOptions& o, const char* phase)
{
  if (o.progress)
    o.progress(phase);
}

/** PCL's own rule for single views: PCA normals turned toward the sensor, no orientation. */
void
estimateTowardSensor(const InputOptions& o, PreparedInput& p)
{
  progress(o, "estimating (PCA, toward the sensor)");
  pcl::NormalEstimationOMP<pcl::PointNormal, pcl::Normal> ne;
  ne.setInputCloud(p.work);
  ne.setKSearch(o.normal_k);
  ne.setNumberOfThreads(static_cast<unsigned>(core::resolveThreads(o.threads)));
  ne.setViewPoint(p.viewpoint[0], p.viewpoint[1], p.viewpoint[2]);
  pcl::PointCloud<pcl::Normal> normals;
  ne.compute(normals);
  p.orientation = OrientationReport{};
  for (std::size_t i = 0; i < p.work->size(); ++i) {
    auto& q = (*p.work)[i];
    q.normal_x = normals[i].normal_x;
    q.normal_y = normals[i].normal_y;
    q.normal_z = normals[i].normal_z;
    if (std::isfinite(q.normal_x) && std::isfinite(q.normal_y) && std::isfinite(q.normal_z))
      ++p.orientation.points;
    else
      ++p.orientation.skipped;
  }
}

/** 3D: estimated (or the given) normals made consistent and outward. */
void
orientOutward3D(const InputOptions& o, PreparedInput& p)
{
  pcl::OutwardNormalEstimation<pcl::PointNormal, pcl::PointNormal> ne;
  ne.setInputCloud(p.work);
  ne.setKSearch(o.normal_k);
  ne.setNumberOfThreads(o.threads);
  ne.setProgressCallback(o.progress);
  if (!p.estimating) {
    pcl::PointCloud<pcl::Normal>::Ptr given(new pcl::PointCloud<pcl::Normal>);
    given->resize(p.work->size());
    for (std::size_t i = 0; i < p.work->size(); ++i)
      (*given)[i] = pcl::Normal((*p.work)[i].normal_x, (*p.work)[i].normal_y, (*p.work)[i].normal_z);
    ne.setInputNormals(given);
  }
  Cloud::Ptr oriented(new Cloud);
  if (!ne.compute(*oriented)) // its PCL_ERROR has said why
    throw InputError(std::string("The normals could not be ") +
                     (p.estimating ? "estimated" : "oriented") + " (see the error above).");
  if (p.work == p.cloud)
    p.cloud = oriented;
  p.work = oriented;
  p.orientation = ne.getReport();
}

/** 2D: the given normals' signs made consistent and outward. */
void
orientOutward2D(const InputOptions& o, PreparedInput& p)
{
  std::vector<float> pos(2 * p.work->size()), nrm(2 * p.work->size());
  for (std::size_t i = 0; i < p.work->size(); ++i) {
    pos[2 * i] = (*p.work)[i].x;
    pos[2 * i + 1] = (*p.work)[i].y;
    nrm[2 * i] = (*p.work)[i].normal_x;
    nrm[2 * i + 1] = (*p.work)[i].normal_y;
  }
  OrientationOptions options;
  options.threads = o.threads;
  p.orientation = orientNormals(pos, nrm, 2, options, o.progress);
  for (std::size_t i = 0; i < p.work->size(); ++i) {
    (*p.work)[i].normal_x = nrm[2 * i];
    (*p.work)[i].normal_y = nrm[2 * i + 1];
  }
}

/** Whether the single-view check follows the normals: chosen rules that made the signs
 * themselves (estimated, or mixed given signs oriented) on a 3D cloud. */
bool
viewCheckApplies(const PreparedInput& p)
{
  return p.auto_normals && p.dim == 3 &&
         (p.normals == NormalRule::Estimate ||
          (p.normals == NormalRule::Orient && p.reason == NormalReason::MixedSigns));
}

/** What the estimation or orientation gave, on PCL's console; throws when no normal came out. */
void
reportNormals(const InputCloud& in, const InputOptions& o, const PreparedInput& p)
{
  if (p.orientation.points == 0)
    throw InputError(format("No normal could be %s for the %zu points of %s: a normal needs "
                            "finite points with at least 3 distinct, non-collinear neighbours "
                            "(a single point, duplicates of one point or points on a line have "
                            "none).",
                            p.estimating ? "estimated" : "oriented", p.work->size(),
                            in.name.c_str()));
  if (p.normals == NormalRule::Viewpoint)
    pcl::console::print_info("Normals estimated in %.3f s (PCA over %d neighbours) for %zu "
                             "points.\n",
                             p.normals_seconds, o.normal_k, p.orientation.points);
  else
    pcl::console::print_info("Normals %s in %.3f s: %s\n",
                             p.estimating ? "estimated and oriented" : "oriented",
                             p.normals_seconds, p.orientation.summary().c_str());
  std::size_t non_finite = 0;
  for (const auto& q : *p.work)
    non_finite += !finite(q);
  if (p.orientation.skipped > non_finite) // non-finite points are reported by the decomposition
    pcl::console::print_warn("%zu points got no normal (too few distinct neighbours): they get "
                             "label 0.\n",
                             p.orientation.skipped - non_finite);
  // (With the automatic rule on a 3D cloud, the warning waits for the single-view check.)
  const bool view_check_follows = viewCheckApplies(p);
  if (!p.orientation.trustworthy() && p.normals != NormalRule::Viewpoint && !view_check_follows)
    pcl::console::print_warn("The normal orientation is doubtful (see docs/normals.md: thin "
                             "parts and sparse sampling); check the result, or try a larger "
                             "-normal-k.\n");
}

/** Estimate or orient the normals of the decomposed points (NormalRule::Estimate, Orient,
 * Viewpoint without normals), then carry them to every point of a subsampled cloud. */
void
estimateNormals(const InputCloud& in, const InputOptions& o, PreparedInput& p)
{
  if (!p.estimating && p.normals != NormalRule::Orient)
    return;
  auto t0 = Clock::now();
  p.mst_ran = !(p.dim == 3 && p.normals == NormalRule::Viewpoint);
  if (!p.mst_ran)
    estimateTowardSensor(o, p);
  else if (p.dim == 3)
    orientOutward3D(o, p);
  else
    orientOutward2D(o, p);
  p.normals_seconds = since(t0);
  reportNormals(in, o, p);
  if (p.subsampled()) {
    t0 = Clock::now();
    transferNormals(*p.work, *p.cloud,
                    p.estimating ? NormalTransfer::Copy : NormalTransfer::SignOnly, o.threads,
                    &p.nearest_work);
    p.transfer_seconds = since(t0);
    pcl::console::print_info("Normals carried to all %zu points from their nearest subsample "
                             "point in %.3f s.\n",
                             p.cloud->size(), p.transfer_seconds);
  }
  else
    detail::carryToCloud(p);
  if (p.estimating)
    detail::clearOutlierNormals(p);
}

/** Single views: consistent normals that nearly all face the sensor, one surface per
 * direction (PCL's scans without a VIEWPOINT) are turned toward it; the few normals the
 * orientation got wrong (noise, edges) would otherwise occlude the rest. */
void
orientSingleView(PreparedInput& p)
{
  if (viewCheckApplies(p)) {
    p.view = singleViewEvidence(*p.cloud, p.viewpoint);
    p.view_checked = true;
    if (p.view.singleView()) {
      p.normals = NormalRule::Viewpoint;
      p.reason = NormalReason::SingleView;
      p.reason_text = "a single view from " + pointText(p.viewpoint) + ": " + p.view.summary();
    }
    else if (!p.orientation.trustworthy())
      pcl::console::print_warn("The normal orientation is doubtful (see docs/normals.md: thin "
                               "parts and sparse sampling); check the result, or try a larger "
                               "-normal-k.\n");
  }
  if (p.normals != NormalRule::Viewpoint)
    return;
  const std::size_t flipped = orientTowardViewpoint(*p.cloud, p.viewpoint);
  if (p.work != p.cloud)
    orientTowardViewpoint(*p.work, p.viewpoint);
  pcl::console::print_info("Normals turned toward the sensor at (%g, %g, %g), %zu flipped (%s).\n",
                           p.viewpoint[0], p.viewpoint[1], p.viewpoint[2], flipped,
                           p.reason_text.c_str());
  pcl::console::print_info("A single view is an open surface seen from one place: its "
                           "components are the parts that one guard on the sensor's side sees "
                           "whole, not parts of a closed shape. For a shape, register views "
                           "from all sides first; for a large scene, -voxel makes it faster.\n");
}
} // namespace

const char*
toString(NormalRule rule)
{
  return kNormalRuleNames[static_cast<int>(rule)];
}

bool
fromString(const std::string& name, NormalRule& rule)
{
  for (int k = 0; k < 6; ++k)
    if (name == kNormalRuleNames[k]) {
      rule = static_cast<NormalRule>(k);
      return true;
    }
  return false;
}

void
InputOptions::validate() const
{
  const auto check = [](bool ok, const char* field, const std::string& rule) {
    if (!ok)
      throw core::OptionError(field, "must be " + rule);
  };
  check(dim == 0 || dim == 2 || dim == 3, "dim", "2, 3 or 0 (auto), got " + std::to_string(dim));
  check(normal_k >= 3 && normal_k <= 1000, "normal_k",
        "a whole number in [3, 1000], got " + std::to_string(normal_k));
  check(threads >= 0, "threads", "0 (all cores) or positive, got " + std::to_string(threads));
  check(std::isfinite(voxel) && voxel >= 0.0, "voxel",
        format("a finite size >= 0 (0 = off), got %g", voxel));
  check(max_points == 0 || max_points >= 100, "max_points",
        "0 (off) or a whole number of at least 100, got " + std::to_string(max_points));
  check(!given_viewpoint || viewpoint.allFinite(), "viewpoint", "finite");
  outlier.validate();
}

PreparedInput
prepareInput(const InputCloud& in, const InputOptions& options)
{
  options.validate();
  if (!in.points)
    throw InputError("No points were given.");
  PreparedInput p;
  p.cloud = in.points; // no copy: a 10M-point cloud is 480 MB
  p.has_normals = in.has_normals;
  chooseNormalRule(in, options, p);
  checkEstimable(in, p);
  chooseDimension(in, options, p);
  checkInward(in, p);
  detail::findInputOutliers(options, p);
  subsampleInput(options, p);
  checkGivenSigns(p, options);
  estimateNormals(in, options, p);
  warnDuplicatePositions(p);
  orientSingleView(p);
  return p;
}

} // namespace pcl_astar
