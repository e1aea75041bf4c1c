/*
 * SPDX-License-Identifier: BSD-3-Clause
 */
#include <pcl_astar/core/kernel.h>

extern "C" {
#include <libqhull_r/qhull_ra.h>
}

#include <algorithm>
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
  // Half-spaces as Qhull wants them: n . y + offset <= 0.
  std::vector<double> hs;
  hs.reserve((visible.size() + 2 * D) * (D + 1));
  std::vector<double> depth; // n_q . (q - x) >= 0 for the visible points
  depth.reserve(visible.size());
  double mean_tight[D] = {};
  std::size_t n_tight = 0;
  for (const std::uint32_t i : visible) {
    const float* q = positions + std::size_t{i} * D;
    const float* n = normals + std::size_t{i} * D;
    double s = 0.0, off = 0.0;
    for (int j = 0; j < D; ++j) {
      s += n[j] * (static_cast<double>(q[j]) - x[j]);
      off -= static_cast<double>(n[j]) * q[j];
    }
    for (int j = 0; j < D; ++j)
      hs.push_back(n[j]);
    hs.push_back(off);
    depth.push_back(s);
    if (s <= tight) {
      ++n_tight;
      for (int j = 0; j < D; ++j)
        mean_tight[j] -= n[j];
    }
  }
  const std::size_t n_vis = visible.size();
  // Box faces: y_j <= hi_j and -y_j <= -lo_j.
  for (int j = 0; j < D; ++j)
    for (int s = -1; s <= 1; s += 2) {
      for (int i = 0; i < D; ++i)
        hs.push_back(i == j ? s : 0.0);
      hs.push_back(s > 0 ? -box_hi[j] : box_lo[j]);
      depth.push_back(s > 0 ? box_hi[j] - x[j] : x[j] - box_lo[j]);
    }
  std::array<double, D> f;
  std::copy(x, x + D, f.begin());
  if (n_tight > 0) {
    // Move x into the kernel along w, the mean inward normal of the tight planes.
    double len = 0.0;
    for (int j = 0; j < D; ++j)
      len += mean_tight[j] * mean_tight[j];
    len = std::sqrt(len);
    if (len > 1e-12) {
      double w[D];
      for (int j = 0; j < D; ++j)
        w[j] = mean_tight[j] / len;
      // Largest step keeping every half-space: depth_q - t * (n_q . w) >= 0 for all q.
      double tmax = 1e-3 * scale;
      const std::size_t total = depth.size();
      for (std::size_t r = 0; r < total; ++r) {
        const double* h = hs.data() + r * (D + 1);
        double nw = 0.0;
        for (int j = 0; j < D; ++j)
          nw += h[j] * w[j];
        if (nw > 0.0 && depth[r] > tight)
          tmax = std::min(tmax, depth[r] / nw);
      }
      const double t = 0.5 * tmax;
      for (int j = 0; j < D; ++j)
        f[j] += t * w[j];
    }
  }
  // Keep only half-spaces that hold f strictly, by a margin Qhull accepts.
  std::vector<double> kept;
  kept.reserve(hs.size());
  const std::size_t total = depth.size();
  for (std::size_t r = 0; r < total; ++r) {
    const double* h = hs.data() + r * (D + 1);
    double v = h[D];
    for (int j = 0; j < D; ++j)
      v += h[j] * f[j];
    if (v < -1e-12 * scale) {
      kept.insert(kept.end(), h, h + D + 1);
    }
    else if (r < n_vis) {
      ++k.dropped;
    }
    else {
      k.error = "the interior point left the clipping box";
      return k;
    }
  }
  k.feasible = f;
  k.halfspaces = kept.size() / (D + 1);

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
  if (exitcode != 0) {
    k.error = "Qhull half-space intersection failed: " +
              (err_is_tmp ? slurp(err) : std::string("(no temporary file for its message)"));
  }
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
    if (k.vertices.empty())
      k.error = "Qhull returned no kernel vertex";
    else {
      k.ok = true;
      k.interior.fill(0.0);
      for (const auto& v : k.vertices)
        for (int j = 0; j < D; ++j)
          k.interior[j] += v[j];
      for (int j = 0; j < D; ++j)
        k.interior[j] /= static_cast<double>(k.vertices.size());
    }
  }
  qh_freeqhull(qh, !qh_ALL);
  int curlong, totlong;
  qh_memfreeshort(qh, &curlong, &totlong);
  if (err)
    std::fclose(err);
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
