/*
 * SPDX-License-Identifier: BSD-3-Clause
 *
 * Shapes generated in code for the tests and benchmarks: oriented samples (positions and
 * outward unit normals, D floats per point) and exact visibility where it is known.
 */
#pragma once

#include <pcl_astar/core/point_data.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <cstddef>
#include <random>
#include <string>
#include <vector>

namespace pcl_astar {
namespace test {

/** One degree in radians. */
constexpr double kDeg = M_PI / 180.0;

struct Samples {
  int dim = 3;
  std::vector<float> pos;
  std::vector<float> nrm;
  std::size_t
  size() const
  {
    return pos.size() / dim;
  }
  void
  add(const double* p, const double* n)
  {
    for (int j = 0; j < dim; ++j) {
      pos.push_back(static_cast<float>(p[j]));
      nrm.push_back(static_cast<float>(n[j]));
    }
  }
};

/** Uniform samples on the sphere of radius r about the origin, in dimension dim. */
inline Samples
sampleSphere(int dim, std::size_t n, double r, unsigned seed)
{
  std::mt19937 rng(seed);
  std::normal_distribution<double> g(0.0, 1.0);
  Samples s;
  s.dim = dim;
  std::vector<double> v(dim), p(dim);
  while (s.size() < n) {
    double len = 0.0;
    for (int j = 0; j < dim; ++j) {
      v[j] = g(rng);
      len += v[j] * v[j];
    }
    len = std::sqrt(len);
    if (len < 1e-9)
      continue;
    for (int j = 0; j < dim; ++j) {
      v[j] /= len;
      p[j] = r * v[j];
    }
    s.add(p.data(), v.data());
  }
  return s;
}

/** An axis-aligned box [lo, hi] in dimension dim. */
struct Box {
  std::vector<double> lo, hi;
  bool
  containsClosed(const double* p, double tol = 0.0) const
  {
    for (std::size_t j = 0; j < lo.size(); ++j)
      if (p[j] < lo[j] - tol || p[j] > hi[j] + tol)
        return false;
    return true;
  }
  /** Whether p lies on a face of this box whose outward normal is n (axis a, sign s). */
  bool
  onFace(const double* p, int a, int s, double tol) const
  {
    const double plane = s > 0 ? hi[a] : lo[a];
    return std::abs(p[a] - plane) <= tol && containsClosed(p, tol);
  }
};

/** Uniform samples on the boundary of a union of boxes, with outward normals: each box's faces
 * are sampled by area, and samples that fall inside another box (or on another box's face with
 * the opposite normal, i.e. an internal wall) are dropped. */
inline Samples
sampleBoxUnion(const std::vector<Box>& boxes, std::size_t n_target, unsigned seed)
{
  const int dim = static_cast<int>(boxes.front().lo.size());
  struct Face {
    std::size_t box;
    int axis, sign;
    double area;
  };
  std::vector<Face> faces;
  double total = 0.0;
  for (std::size_t b = 0; b < boxes.size(); ++b)
    for (int a = 0; a < dim; ++a)
      for (int s = -1; s <= 1; s += 2) {
        double area = 1.0;
        for (int j = 0; j < dim; ++j)
          if (j != a)
            area *= boxes[b].hi[j] - boxes[b].lo[j];
        faces.push_back({b, a, s, area});
        total += area;
      }
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  Samples out;
  out.dim = dim;
  std::vector<double> p(dim), nrm(dim);
  // Draw n_target samples on all faces; the dropped ones make the result a little smaller.
  for (std::size_t k = 0; k < n_target; ++k) {
    double pick = u(rng) * total;
    std::size_t f = 0;
    while (f + 1 < faces.size() && pick > faces[f].area) {
      pick -= faces[f].area;
      ++f;
    }
    const Face& face = faces[f];
    const Box& box = boxes[face.box];
    for (int j = 0; j < dim; ++j) {
      p[j] = box.lo[j] + u(rng) * (box.hi[j] - box.lo[j]);
      nrm[j] = 0.0;
    }
    p[face.axis] = face.sign > 0 ? box.hi[face.axis] : box.lo[face.axis];
    nrm[face.axis] = face.sign;
    bool keep = true;
    for (std::size_t b = 0; b < boxes.size() && keep; ++b) {
      if (b == face.box || !boxes[b].containsClosed(p.data()))
        continue;
      // Inside another closed box: keep only if it is on that box's face with the same normal.
      keep = boxes[b].onFace(p.data(), face.axis, face.sign, 1e-12);
    }
    if (keep)
      out.add(p.data(), nrm.data());
  }
  return out;
}

/** Exact visibility in a union of boxes: the closed segment x-p lies in the union, i.e. the
 * parameter intervals of the segment inside each box cover [0, 1]. */
inline bool
segmentInBoxUnion(const std::vector<Box>& boxes, const double* x, const float* p)
{
  const std::size_t dim = boxes.front().lo.size();
  std::vector<std::pair<double, double>> iv;
  for (const Box& b : boxes) {
    double t0 = 0.0, t1 = 1.0;
    bool empty = false;
    for (std::size_t j = 0; j < dim && !empty; ++j) {
      const double d = static_cast<double>(p[j]) - x[j];
      // Samples are stored as floats: allow their rounding (about 6e-8 relative).
      const double tol = 1e-6 * (1.0 + std::abs(b.hi[j]) + std::abs(b.lo[j]));
      if (std::abs(d) < 1e-15) {
        if (x[j] < b.lo[j] - tol || x[j] > b.hi[j] + tol)
          empty = true;
        continue;
      }
      double ta = (b.lo[j] - tol - x[j]) / d, tb = (b.hi[j] + tol - x[j]) / d;
      if (ta > tb)
        std::swap(ta, tb);
      t0 = std::max(t0, ta);
      t1 = std::min(t1, tb);
      if (t0 > t1)
        empty = true;
    }
    if (!empty)
      iv.emplace_back(t0, t1);
  }
  std::sort(iv.begin(), iv.end());
  double reach = 0.0;
  for (const auto& [a, b] : iv) {
    if (a > reach + 1e-12)
      return false;
    reach = std::max(reach, b);
  }
  return reach >= 1.0 - 1e-12;
}

/** Uniform samples on a torus about the z axis (major radius R, minor radius r). */
inline Samples
sampleTorus(std::size_t n, double R, double r, unsigned seed)
{
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> u(0.0, 2.0 * M_PI), w(0.0, 1.0);
  Samples s;
  s.dim = 3;
  while (s.size() < n) {
    const double a = u(rng), b = u(rng);
    // Area element is proportional to R + r cos b: rejection sampling.
    if (w(rng) * (R + r) > R + r * std::cos(b))
      continue;
    const double nrm[3] = {std::cos(b) * std::cos(a), std::cos(b) * std::sin(a), std::sin(b)};
    const double p[3] = {(R + r * std::cos(b)) * std::cos(a), (R + r * std::cos(b)) * std::sin(a),
                         r * std::sin(b)};
    s.add(p, nrm);
  }
  return s;
}

/** Random union of k boxes in dimension dim that overlap a common central box, so the union is
 * connected; a rich non-convex test shape in any dimension. */
inline std::vector<Box>
randomBoxUnion(int dim, int k, unsigned seed)
{
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  std::vector<Box> boxes;
  for (int b = 0; b < k; ++b) {
    Box box;
    box.lo.resize(dim);
    box.hi.resize(dim);
    for (int j = 0; j < dim; ++j) {
      const double c = 0.5 + (u(rng) - 0.5) * 1.2;
      const double h = 0.1 + 0.5 * u(rng);
      box.lo[j] = std::min(c - h, 0.45);
      box.hi[j] = std::max(c + h, 0.55);
    }
    boxes.push_back(box);
  }
  return boxes;
}

/** The L of the tests: [0,2]x[0,1]x[0,1] and [0,1]x[1,2]x[0,1]. */
inline std::vector<Box>
lShape()
{
  return {Box{{0, 0, 0}, {2, 1, 1}}, Box{{0, 1, 0}, {1, 2, 1}}};
}

struct PrecisionRecall {
  std::size_t tp = 0, fp = 0, fn = 0, tn = 0;
  double
  precision() const
  {
    return tp + fp == 0 ? 1.0 : static_cast<double>(tp) / static_cast<double>(tp + fp);
  }
  double
  recall() const
  {
    return tp + fn == 0 ? 1.0 : static_cast<double>(tp) / static_cast<double>(tp + fn);
  }
  void
  add(bool predicted, bool truth)
  {
    if (predicted && truth)
      ++tp;
    else if (predicted)
      ++fp;
    else if (truth)
      ++fn;
    else
      ++tn;
  }
};

/** The samples as the core's PointData (with its box tree unless \a tree is false). */
template <int D>
core::PointData<D>
makeData(const Samples& s, bool tree = true, std::size_t leaf = 16)
{
  return core::PointData<D>(s.pos.data(), s.nrm.data(), s.size(), tree, leaf);
}

} // namespace test
} // namespace pcl_astar
