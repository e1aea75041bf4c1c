/*
 * SPDX-License-Identifier: BSD-3-Clause
 */
#include <pcl_astar/core/kernel.h>

extern "C" {
#include <libqhull_r/qhull_ra.h>
}

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdio>
#include <sstream>

namespace pcl_astar {
namespace core {

namespace {

/** Reads what Qhull wrote to its error stream, for the error message. */
std::string
slurp(FILE* f)
{
  if (!f)
    return "";
  std::fflush(f);
  std::rewind(f);
  std::string s;
  char buf[512];
  while (std::fgets(buf, sizeof buf, f) && s.size() < 2000)
    s += buf;
  while (!s.empty() && (s.back() == '\n' || s.back() == ' '))
    s.pop_back();
  return s;
}

/** The half-spaces of a kernel, as Qhull wants them (n . y + offset <= 0, D + 1 numbers
 * each): one per visible point, then the 2D faces of the clipping box; and the depth of the
 * guard x in each (>= 0 inside). */
template <int D>
struct HalfSpaces {
  std::vector<double> hs;
  std::vector<double> depth;
  std::size_t visible = 0;      ///< the first `visible` half-spaces come from the points
  std::array<double, D> mean_tight{}; ///< sum of the inward normals of the planes through x
  std::size_t tight = 0;        ///< how many planes pass (nearly) through x
};

/** The points a guard \a x sees (\a visible: indices into the D floats a point of
 * \a positions and \a normals), whose half-spaces bound its kernel. */
struct Seen {
  const float* positions;
  const float* normals;
  const std::vector<std::uint32_t>& visible;
  const double* x;
};

/** The half-spaces of the points \a seen, with room kept for the box's faces (addBoxFaces). */
template <int D>
HalfSpaces<D>
pointHalfSpaces(const Seen& seen, double tight)
{
  const auto& [positions, normals, visible, x] = seen;
  HalfSpaces<D> h;
  h.visible = visible.size();
  h.hs.reserve((visible.size() + 2 * D) * (D + 1));
  h.depth.reserve(visible.size() + 2 * D);
  for (const std::uint32_t i : visible) {
    const float* q = positions + std::size_t{i} * D;
    const float* n = normals + std::size_t{i} * D;
    double s = 0.0, off = 0.0;
    for (int j = 0; j < D; ++j) {
      s += n[j] * (static_cast<double>(q[j]) - x[j]);
      off -= static_cast<double>(n[j]) * q[j];
    }
    for (int j = 0; j < D; ++j)
      h.hs.push_back(n[j]);
    h.hs.push_back(off);
    h.depth.push_back(s);
    if (s <= tight) {
      ++h.tight;
      for (int j = 0; j < D; ++j)
        h.mean_tight[j] -= n[j];
    }
  }
  return h;
}

/** The 2D faces of the clipping box appended to \a h: y_j <= hi_j and -y_j <= -lo_j. */
template <int D>
void
addBoxFaces(HalfSpaces<D>& h, const double* x, const double* box_lo, const double* box_hi)
{
  for (int j = 0; j < D; ++j)
    for (int s = -1; s <= 1; s += 2) {
      for (int i = 0; i < D; ++i)
        h.hs.push_back(i == j ? s : 0.0);
      h.hs.push_back(s > 0 ? -box_hi[j] : box_lo[j]);
      h.depth.push_back(s > 0 ? box_hi[j] - x[j] : x[j] - box_lo[j]);
    }
}

/** A point strictly inside the kernel for Qhull: x itself, or x moved along the mean inward
 * normal of the planes through it, half as far as the nearest other plane allows. */
template <int D>
std::array<double, D>
interiorStart(const HalfSpaces<D>& h, const double* x, double tight, double scale)
{
  std::array<double, D> f;
  std::copy(x, x + D, f.begin());
  if (h.tight == 0)
    return f;
  double len = 0.0;
  for (int j = 0; j < D; ++j)
    len += h.mean_tight[j] * h.mean_tight[j];
  len = std::sqrt(len);
  if (!(len > 1e-12))
    return f;
  double w[D];
  for (int j = 0; j < D; ++j)
    w[j] = h.mean_tight[j] / len;
  // Largest step keeping every half-space: depth_q - t * (n_q . w) >= 0 for all q.
  double tmax = 1e-3 * scale;
  for (std::size_t r = 0; r < h.depth.size(); ++r) {
    const double* hr = h.hs.data() + r * (D + 1);
    double nw = 0.0;
    for (int j = 0; j < D; ++j)
      nw += hr[j] * w[j];
    if (nw > 0.0 && h.depth[r] > tight)
      tmax = std::min(tmax, h.depth[r] / nw);
  }
  for (int j = 0; j < D; ++j)
    f[j] += 0.5 * tmax * w[j];
  return f;
}

/** Qhull's half-space intersection ("H" at the interior point f) of \a kept: the kernel's
 * vertices and their mean, or an error with Qhull's own message. */
template <int D>
void
intersect(std::vector<double>& kept, const std::array<double, D>& f, Kernel<D>& k)
{
  std::ostringstream cmd;
  cmd.precision(17);
  cmd << "qhull H";
  for (int j = 0; j < D; ++j)
    cmd << (j ? "," : "") << f[j];
  cmd << " Pp";
  std::string command = cmd.str();
  qhT qh_struct;
  qhT* qh = &qh_struct;
  // Qhull writes its messages to this stream and must never get a null one (it would print
  // through it on an error): a temporary file to read the message back, else /dev/null (when
  // no temporary file can be made: descriptors or /tmp exhausted), else stderr.
  FILE* err = std::tmpfile();
  const bool err_is_tmp = err != nullptr;
  if (!err)
    err = std::fopen("/dev/null", "w");
  FILE* const err_stream = err ? err : stderr;
  QHULL_LIB_CHECK
  qh_zero(qh, err_stream);
  const int exitcode = qh_new_qhull(qh, D + 1, static_cast<int>(k.halfspaces), kept.data(),
                                    False, &command[0], nullptr, err_stream);
  if (exitcode != 0)
    k.error = "Qhull half-space intersection failed: " +
              (err_is_tmp ? slurp(err) : std::string("(no temporary file for its message)"));
  else {
    facetT* facet;
    FORALLfacets
    {
      if (facet->offset > 0)
        continue; // unbounded direction: cannot happen with the box, be safe
      std::array<double, D> v;
      bool finite = true;
      for (int j = 0; j < D; ++j) {
        v[j] = facet->normal[j] / -facet->offset + qh->feasible_point[j];
        finite = finite && std::isfinite(v[j]);
      }
      if (finite)
        k.vertices.push_back(v);
    }
  }
  qh_freeqhull(qh, !qh_ALL);
  int curlong, totlong;
  qh_memfreeshort(qh, &curlong, &totlong);
  if (err)
    std::fclose(err);
}

} // namespace

template <int D>
Kernel<D>
computeKernel(const float* positions,
              const float* normals,
              const std::vector<std::uint32_t>& visible,
              const double* x,
              const double* box_lo,
              const double* box_hi)
{
  Kernel<D> k;
  double scale = 0.0;
  for (int j = 0; j < D; ++j) {
    if (!(box_lo[j] < x[j] && x[j] < box_hi[j])) {
      k.error = "the guard is not strictly inside the clipping box";
      return k;
    }
    scale = std::max(scale, box_hi[j] - box_lo[j]);
  }
  const double tight = 1e-9 * scale;
  HalfSpaces<D> h = pointHalfSpaces<D>({positions, normals, visible, x}, tight);
  addBoxFaces<D>(h, x, box_lo, box_hi);
  const std::array<double, D> f = interiorStart<D>(h, x, tight, scale);
  // Keep only half-spaces that hold f strictly, by a margin Qhull accepts.
  std::vector<double> kept;
  kept.reserve(h.hs.size());
  for (std::size_t r = 0; r < h.depth.size(); ++r) {
    const double* hr = h.hs.data() + r * (D + 1);
    double v = hr[D];
    for (int j = 0; j < D; ++j)
      v += hr[j] * f[j];
    if (v < -1e-12 * scale)
      kept.insert(kept.end(), hr, hr + D + 1);
    else if (r < h.visible)
      ++k.dropped;
    else {
      k.error = "the interior point left the clipping box";
      return k;
    }
  }
  k.feasible = f;
  k.halfspaces = kept.size() / (D + 1);
  intersect<D>(kept, f, k);
  if (!k.error.empty())
    return k;
  if (k.vertices.empty()) {
    k.error = "Qhull returned no kernel vertex";
    return k;
  }
  k.ok = true;
  k.interior.fill(0.0);
  for (const auto& v : k.vertices)
    for (int j = 0; j < D; ++j)
      k.interior[j] += v[j];
  for (int j = 0; j < D; ++j)
    k.interior[j] /= static_cast<double>(k.vertices.size());
  return k;
}

template PCL_ASTAR_CORE_EXPORTS Kernel<2>
computeKernel<2>(const float*, const float*, const std::vector<std::uint32_t>&, const double*,
                 const double*, const double*);
template PCL_ASTAR_CORE_EXPORTS Kernel<3>
computeKernel<3>(const float*, const float*, const std::vector<std::uint32_t>&, const double*,
                 const double*, const double*);
template PCL_ASTAR_CORE_EXPORTS Kernel<4>
computeKernel<4>(const float*, const float*, const std::vector<std::uint32_t>&, const double*,
                 const double*, const double*);

} // namespace core
} // namespace pcl_astar
