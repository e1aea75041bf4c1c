/*
 * SPDX-License-Identifier: BSD-3-Clause
 *
 * Private to disc_visibility.cpp: the cube map's geometry (a direction's face and pixel, the
 * pixels a disc covers), the rasterisation of one disc into a face's rows, and the depth test
 * of pass 2.
 */
#pragma once

#include <pcl_astar/core/disc_visibility.h>

#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <string>

#ifdef _OPENMP
#include <omp.h>
#endif

namespace pcl_astar {
namespace core {
namespace {

/** Whether a point at offset u from the viewpoint (n.u = \a nu, |u|^2 = \a u2) can be seen: its
 * outward normal faces away from the viewpoint, or it is the viewpoint itself. A point seen
 * exactly edge-on (nu = 0: the ray runs in its tangent plane, as from a guard in the plane of a
 * flat face) is not: exact ray casting blocks such rays at the face's edge, and a view along a
 * face sees none of it. */
inline bool
facesViewpoint(double nu, double u2)
{
  return nu > 0.0 || (nu == 0.0 && u2 == 0.0);
}

/** The axes of face coordinate m on a face whose own axis is a. */
constexpr int
faceAxis(int a, int m)
{
  return m < a ? m : m + 1;
}

/** The face and pixel of direction u (not zero) on a cube map of R pixels a side, face_pixels
 * a face. */
template <int D>
inline std::size_t
pixelIndex(int R, std::size_t face_pixels, const double* u)
{
  int a = 0;
  for (int j = 1; j < D; ++j)
    if (std::abs(u[j]) > std::abs(u[a]))
      a = j;
  const int f = 2 * a + (u[a] < 0.0 ? 1 : 0);
  const double ua = std::abs(u[a]);
  std::size_t index = 0, stride = 1;
  for (int m = 0; m < D - 1; ++m) {
    const double c = u[faceAxis(a, m)] / ua;
    // c in [-1, 1] (a is the largest axis): the product is >= 0, and truncation is its floor.
    const int k = std::clamp(static_cast<int>((c + 1.0) * 0.5 * R), 0, R - 1);
    index += static_cast<std::size_t>(k) * stride;
    stride *= static_cast<std::size_t>(R);
  }
  return static_cast<std::size_t>(f) * face_pixels + index;
}

/** The pixel box [lo, hi] (per face coordinate) on face f of a cube map of R pixels a side that
 * the ball of radius r about offset u from the viewpoint may reach; false when it misses the
 * face. The disc lies in that ball: on a face at distance ua > r along the face's axis, face
 * coordinate c = u_b / ua moves by at most r sqrt(1 + c^2) / (ua - r). */
template <int D>
bool
pixelBox(int R, const double* u, double r, int f, int* lo, int* hi)
{
  const int a = f >> 1;
  const double ua = ((f & 1) ? -1.0 : 1.0) * u[a];
  if (ua <= -r)
    return false; // wholly behind this face
  // The face sees the cone y_a >= |y_b| (every other axis b): the ball must reach each of its
  // bounding half-spaces y_a -/+ y_b >= 0.
  for (int m = 0; m < D - 1; ++m)
    if (ua - std::abs(u[faceAxis(a, m)]) < -r * M_SQRT2)
      return false;
  for (int m = 0; m < D - 1; ++m) {
    if (ua <= r) { // the ball reaches the face's plane through x: the whole face
      lo[m] = 0;
      hi[m] = R - 1;
      continue;
    }
    const double c = u[faceAxis(a, m)] / ua;
    const double h = r * std::sqrt(1.0 + c * c) / (ua - r);
    const double c0 = std::max(-1.0, c - h), c1 = std::min(1.0, c + h);
    if (c0 > c1)
      return false;
    // c0 >= -1 and c1 >= c0: both products are >= 0, and truncation is their floor.
    lo[m] = std::clamp(static_cast<int>((c0 + 1.0) * 0.5 * R), 0, R - 1);
    hi[m] = std::clamp(static_cast<int>((c1 + 1.0) * 0.5 * R), 0, R - 1);
  }
  return true;
}

/** Whether the ball of radius r about offset u (largest axis a) lies wholly within its own face's
 * cone, on a cube map of R pixels a side; its pixel box there in [lo, hi] (per face coordinate)
 * as far as it was found (what pixelBox gives for that face, when true). */
template <int D>
bool
ballOnOwnFace(int R, const double* u, double r, int a, int* lo, int* hi)
{
  const double ua = std::abs(u[a]);
  bool inside_one_face = ua > r;
  for (int m = 0; m < D - 1 && inside_one_face; ++m) {
    const double c = u[faceAxis(a, m)] / ua;
    const double h = r * std::sqrt(1.0 + c * c) / (ua - r);
    const double c0 = c - h, c1 = c + h;
    inside_one_face = c0 >= -1.0 && c1 <= 1.0;
    lo[m] = std::clamp(static_cast<int>((c0 + 1.0) * 0.5 * R), 0, R - 1);
    hi[m] = std::clamp(static_cast<int>((c1 + 1.0) * 0.5 * R), 0, R - 1);
  }
  return inside_one_face;
}

/** Calls fn(pixel) for each pixel of the box [lo, hi] (per face coordinate) of a face R pixels
 * a side; pixel: the index within the face. */
template <int F, typename Fn>
void
forEachPixel(int R, const int* lo, const int* hi, Fn&& fn)
{
  int idx[F];
  std::copy(lo, lo + F, idx);
  for (;;) {
    std::size_t pixel = 0, stride = 1;
    for (int m = 0; m < F; ++m) {
      pixel += static_cast<std::size_t>(idx[m]) * stride;
      stride *= static_cast<std::size_t>(R);
    }
    fn(pixel);
    int m = 0;
    while (m < F && idx[m] == hi[m]) {
      idx[m] = lo[m];
      ++m;
    }
    if (m == F)
      break;
    ++idx[m];
  }
}

/** Files disc number \a disc (offset d from the viewpoint, its ball of radius \a reach) as
 * (pixel << 32) | disc in \a pairs for every pixel of a cube map of R pixels a side, face_pixels
 * a face, that the ball may reach. */
template <int D>
void
fileBall(int R, std::size_t face_pixels, const double* d, double reach, std::uint64_t disc, std::vector<std::uint64_t>& pairs)
{
  int a = 0;
  for (int j = 1; j < D; ++j)
    if (std::abs(d[j]) > std::abs(d[a]))
      a = j;
  const int own = 2 * a + (d[a] < 0.0 ? 1 : 0);
  int lo[D - 1], hi[D - 1];
  for (int f = 0; f < 2 * D; ++f) {
    const int face = f == 0 ? own : (f == own ? 0 : f); // its own face first
    if (!pixelBox<D>(R, d, reach, face, lo, hi))
      continue;
    const std::uint64_t first = static_cast<std::uint64_t>(face) * face_pixels;
    forEachPixel<D - 1>(R, lo, hi, [&](std::size_t pixel) { pairs.push_back(((first + pixel) << 32) | disc); });
    // The ball wholly within its own face's cone reaches no other face.
    if (face == own) {
      bool inside = std::abs(d[a]) > reach;
      for (int m = 0; m < D - 1 && inside; ++m)
        inside = std::abs(d[a]) - std::abs(d[faceAxis(a, m)]) > reach * M_SQRT2;
      if (inside)
        return;
    }
  }
}

/** Counting sort of \a pairs ((pixel << 32) | disc) by pixel: the discs of pixel p are
 * entry[start[p] .. start[p + 1]), in their order in pairs. */
inline void
binByPixel(const std::vector<std::uint64_t>& pairs, std::size_t pixels, std::vector<std::uint32_t>& start,
           std::vector<std::uint32_t>& entry, std::vector<std::uint32_t>& fill)
{
  start.assign(pixels + 1, 0);
  for (const std::uint64_t e : pairs)
    ++start[(e >> 32) + 1];
  for (std::size_t px = 0; px < pixels; ++px)
    start[px + 1] += start[px];
  entry.resize(pairs.size());
  fill.assign(start.begin(), start.end() - 1);
  for (const std::uint64_t e : pairs)
    entry[fill[e >> 32]++] = static_cast<std::uint32_t>(e);
}

} // namespace

/** Pass 2's depth test, its maps and rule held in locals: for u = p - x (|u|^2 = u2) of touch
 * radius \a radius, hidden by a back disc more than touch * radius (+ depth_slack) in front of
 * it, or (with a front map) by another disc more than (touch + 2) * radius in front. */
struct DepthTest {
  bool bilinear_flag;
  const float* back;
  const float* front; ///< null: no front map
  int R;
  std::size_t face_pixels;
  double touch;
  double depth_slack; ///< DiscModel::depthSlack(), added to touch * radius
  /** The near front discs (null: none): per disc offset (D), normal (D), n.offset, r^2; the
   * discs of each pixel of a coarse map (near_R a side), entries [start[p], start[p + 1]). */
  const double* near_disc;
  const std::uint32_t* near_start;
  const std::uint32_t* near_entry;
  int near_R;
  std::size_t near_face_pixels;

  /** Whether the back discs leave u at squared depth \a d2 seen, the four pixel centres
   * around its direction weighted bilinearly: seen when the centres that see it weigh at least
   * one half. At a face's border, its own pixel alone. */
  template <int D>
  bool
  backPassesBilinear(const double* u, double d2) const
  {
    int a = 0;
    for (int j = 1; j < D; ++j)
      if (std::abs(u[j]) > std::abs(u[a]))
        a = j;
    const double half_r_over_ua = 0.5 * R / std::abs(u[a]);
    int k0[D];
    double t[D];
    bool border = false;
    for (int m = 0; m < D - 1; ++m) {
      // The pixel-centre coordinate, in [-0.5, R - 0.5]: its floor as int arithmetic (s > -1).
      const double s = (u[faceAxis(a, m)] * half_r_over_ua + 0.5 * R) - 0.5;
      k0[m] = static_cast<int>(s + 1.0) - 1;
      t[m] = s - k0[m];
      border = border || k0[m] < 0 || k0[m] + 1 > R - 1;
    }
    if (border)
      return static_cast<double>(back[pixelIndex<D>(R, face_pixels, u)]) >= d2;
    const int f = 2 * a + (u[a] < 0.0 ? 1 : 0);
    const float* face = back + static_cast<std::size_t>(f) * face_pixels;
    auto sees = [d2](float depth2) { return static_cast<double>(depth2) >= d2; };
    if constexpr (D == 3) {
      const float* p0 = face + static_cast<std::size_t>(k0[1]) * static_cast<std::size_t>(R) + k0[0];
      const float* p1 = p0 + R;
      const double w00 = (1.0 - t[0]) * (1.0 - t[1]), w10 = t[0] * (1.0 - t[1]),
                   w01 = (1.0 - t[0]) * t[1], w11 = t[0] * t[1];
      const double weight = (sees(p0[0]) ? w00 : 0.0) + (sees(p0[1]) ? w10 : 0.0) +
                            (sees(p1[0]) ? w01 : 0.0) + (sees(p1[1]) ? w11 : 0.0);
      return weight >= 0.5;
    }
    else {
      const float* p0 = face + k0[0];
      return (sees(p0[0]) ? 1.0 - t[0] : 0.0) + (sees(p0[1]) ? t[0] : 0.0) >= 0.5;
    }
  }

  /** Whether a near front disc meets the segment from the viewpoint to u nearer than \a limit
   * (|u| = len). */
  template <int D>
  bool
  nearFrontHides(const double* u, double len, double limit) const
  {
    const std::size_t pixel = pixelIndex<D>(near_R, near_face_pixels, u);
    for (std::uint32_t k = near_start[pixel]; k < near_start[pixel + 1]; ++k) {
      const double* d = near_disc + static_cast<std::size_t>(near_entry[k]) * (2 * D + 2);
      double nu = 0.0;
      for (int j = 0; j < D; ++j)
        nu += d[D + j] * u[j];
      if (!(nu > 0.0))
        continue; // the ray meets the disc's plane behind the viewpoint, or never
      // lambda = d[2D] / nu: the crossing, at lambda * len from the viewpoint, must be nearer
      // than limit (compared without the division, nu > 0, which most discs fail).
      if (!(d[2 * D] * len < limit * nu))
        continue;
      const double lambda = d[2 * D] / nu;
      double e2 = 0.0;
      for (int j = 0; j < D; ++j) {
        const double e = lambda * u[j] - d[j];
        e2 += e * e;
      }
      if (e2 <= d[2 * D + 1])
        return true;
    }
    return false;
  }

  template <int D>
  bool
  seen(const double* u, double u2, double radius) const
  {
    const double slack = touch * radius + depth_slack;
    if (!(u2 > slack * slack))
      return true;
    const double d = std::sqrt(u2) - slack;
    if (bilinear_flag) {
      if (!backPassesBilinear<D>(u, d * d))
        return false;
    }
    else if (!(static_cast<double>(back[pixelIndex<D>(R, face_pixels, u)]) >= d * d))
      return false;
    if (front == nullptr && near_disc == nullptr)
      return true;
    const double len = std::sqrt(u2);
    const double df = len - (slack + 2.0 * radius);
    if (df <= 0.0)
      return true;
    if (front != nullptr &&
        !(static_cast<double>(front[pixelIndex<D>(R, face_pixels, u)]) >= df * df))
      return false;
    return near_disc == nullptr || !nearFrontHides<D>(u, len, df);
  }
};

namespace {

/** One row of pixels of a cube-map face: rays w = w0 + c e_b0 through the pixel centres
 * c = (k + 0.5) scale - 1, with n.w = alpha + beta c for the disc's normal n. */
template <int D>
struct FaceRow {
  const double* w0;
  double w0w0, alpha, beta;
  int b0;
  double scale;
  float* pixels; ///< the row's first pixel
};

/** floor and ceil of a double in int range, as integer arithmetic: x86-64's baseline (no
 * SSE4.1 rounding instruction) turns std::floor into a slow sequence, and these ran for every
 * row of every disc (a tenth of a query). */
inline int
floorInt(double x)
{
  const int i = static_cast<int>(x); // truncation toward zero
  return i - (x < i ? 1 : 0);
}
inline int
ceilInt(double x)
{
  const int i = static_cast<int>(x);
  return i + (x > i ? 1 : 0);
}

/** The footprint on face (a, sigma) of a disc wholly in front of it (centre at offset u from
 * the viewpoint, |u|^2 = u2, normal n, nu = n.u, squared radius r2): the face coordinates
 * (x, y) (of axes b0, b1) whose ray w = sigma e_a + x e_b0 + y e_b1 meets the disc's plane
 * within its radius, |nu w - (n.w) u|^2 <= r2 (n.w)^2, i.e. w^T M w <= 0 with
 * M = nu^2 I - nu (u n^T + n u^T) + (u2 - r2) n n^T. On the face that is the ellipse
 * A x^2 + 2 H x y + Bq y^2 + 2 G x + 2 F y + C <= 0 (in 2D: A x^2 + 2 G x + C <= 0). Six entries
 * of M, no division: the conic of the rows (FaceConic) took four square roots and five
 * divisions a disc, most of a query's time on discs a few pixels wide. */
template <int D>
struct FaceEllipse {
  static constexpr int F = D - 1;
  int a = 0, b0 = 0, b1 = 0;
  double sigma = 1.0, A = 0.0, H = 0.0, Bq = 0.0, G = 0.0, Fy = 0.0, C = 0.0;
  double na = 0.0, nb0 = 0.0, nb1 = 0.0, nu2 = 0.0;

  FaceEllipse() = default;
  FaceEllipse(int a_, double sigma_, const double* u, const float* n, double nu, double u2, double r2)
  : a(a_), b0(faceAxis(a_, 0)), b1(F == 2 ? faceAxis(a_, F - 1) : a_), sigma(sigma_)
  {
    na = n[a];
    nb0 = n[b0];
    nb1 = F == 2 ? static_cast<double>(n[b1]) : 0.0;
    nu2 = nu * nu;
    const double k = u2 - r2;
    auto m = [&](int i, int j, double ni, double nj) {
      return (i == j ? nu2 : 0.0) - nu * (u[i] * nj + ni * u[j]) + k * ni * nj;
    };
    A = m(b0, b0, nb0, nb0);
    G = sigma * m(a, b0, na, nb0);
    C = m(a, a, na, na);
    if constexpr (F == 2) {
      H = m(b0, b1, nb0, nb1);
      Bq = m(b1, b1, nb1, nb1);
      Fy = sigma * m(a, b1, na, nb1);
    }
  }

  /** The footprint's bounding box in face coordinates, [lo[m], hi[m]] per face coordinate m;
   * false when the footprint is not a bounded ellipse. */
  bool
  bounds(double* lo, double* hi) const
  {
    if (!(A > 0.0))
      return false;
    if constexpr (F == 2) {
      // The rows y where the row's quadratic in x has roots: (H y + G)^2 - A (Bq y^2 + 2 F y + C)
      // >= 0, i.e. e2 y^2 + 2 e1 y + e0 >= 0; the columns likewise.
      const double e2 = H * H - A * Bq;
      if (!(e2 < 0.0))
        return false;
      const double ey1 = H * G - A * Fy, ey0 = G * G - A * C;
      const double ex1 = H * Fy - Bq * G, ex0 = Fy * Fy - Bq * C;
      const double hy = ey1 * ey1 - e2 * ey0, hx = ex1 * ex1 - e2 * ex0;
      if (!(hy >= 0.0) || !(hx >= 0.0) || !std::isfinite(hy) || !std::isfinite(hx))
        return false;
      const double ry = std::sqrt(hy), rx = std::sqrt(hx), inv = 1.0 / e2;
      lo[0] = (-ex1 + rx) * inv; // e2 < 0: lo <= hi
      hi[0] = (-ex1 - rx) * inv;
      lo[1] = (-ey1 + ry) * inv;
      hi[1] = (-ey1 - ry) * inv;
    }
    else {
      const double h = G * G - A * C;
      if (!(h >= 0.0) || !std::isfinite(h))
        return false;
      const double root = std::sqrt(h);
      lo[0] = (-G - root) / A;
      hi[0] = (-G + root) / A;
    }
    return true;
  }

  /** Narrows the pixels [lo, hi] (per face coordinate; R pixels a side) to those whose centres
   * the face-coordinate box [blo, bhi] may hold, a hair wider (the rows' own roots decide). */
  static void
  narrow(int R, const double* blo, const double* bhi, int* lo, int* hi)
  {
    constexpr double kMargin = 0.05; // pixels
    const double per_pixel = 0.5 * R;
    for (int m = 0; m < F; ++m) {
      // pixel centres (k + 0.5) / per_pixel - 1 within the box (clamped before the conversion)
      const double k0 = std::clamp((blo[m] + 1.0) * per_pixel - 0.5 - kMargin, -2.0, R + 2.0);
      const double k1 = std::clamp((bhi[m] + 1.0) * per_pixel - 0.5 + kMargin, -2.0, R + 2.0);
      lo[m] = std::max(lo[m], ceilInt(k0));
      hi[m] = std::min(hi[m], floorInt(k1));
    }
  }

  /** Keeps the nearest depth of the disc in the pixels of rows [lo[1], hi[1]] (one row in 2D),
   * columns [lo[0], hi[0]], of \a face (R pixels a side) within the footprint; true if any. In
   * two loops: first every row's span, the roots of its quadratic in x (no branch on the data: a
   * row without roots gets an empty span), so that the rows' square roots overlap; then the
   * spans' pixels. One loop per row, each waiting for its own root and mispredicting its end,
   * took a fifth longer. \a span, \a rowv: scratch of two per row. */
  bool
  rasterise(int R, const int* lo, const int* hi, float* face, int* span, double* rowv) const
  {
    if (!(A > 0.0)) // (no bounded footprint along the rows)
      return false;
    const double scale = 2.0 / R, per_pixel = 0.5 * R, inv_a = 1.0 / A;
    const int row_lo = F == 2 ? lo[F - 1] : 0, rows = F == 2 ? hi[F - 1] - lo[F - 1] + 1 : 1;
    for (int t = 0; t < rows; ++t) {
      const double y = F == 2 ? (row_lo + t + 0.5) * scale - 1.0 : 0.0;
      const double hy = H * y + G, cy = (Bq * y + 2.0 * Fy) * y + C;
      const double disc = hy * hy - A * cy;
      const double root = std::sqrt(disc >= 0.0 ? disc : 0.0);
      const double xl = (-hy - root) * inv_a, xr = (-hy + root) * inv_a;
      int first = std::max(lo[0], ceilInt(std::clamp((xl + 1.0) * per_pixel - 0.5, -2.0, hi[0] + 2.0)));
      int last = std::min(hi[0], floorInt(std::clamp((xr + 1.0) * per_pixel - 0.5, first - 2.0, hi[0] + 2.0)));
      if (!(disc >= 0.0)) {
        first = 1;
        last = 0;
      }
      span[2 * t] = first;
      span[2 * t + 1] = last;
      rowv[2 * t] = sigma * na + nb1 * y; // n.w at x = 0
      rowv[2 * t + 1] = 1.0 + y * y;      // |w|^2 at x = 0
    }
    bool hit = false;
    for (int t = 0; t < rows; ++t) {
      const int first = span[2 * t], last = span[2 * t + 1];
      const double alpha = rowv[2 * t], w0w0 = rowv[2 * t + 1];
      float* pixels = face + (F == 2 ? static_cast<std::size_t>(row_lo + t) * static_cast<std::size_t>(R) : 0);
      for (int k = first; k <= last; ++k) {
        const double c = (k + 0.5) * scale - 1.0;
        const double nw = alpha + nb0 * c;
        const float d2 = static_cast<float>(nu2 * (w0w0 + c * c) / (nw * nw));
        float& z = pixels[k];
        z = std::min(z, d2);
      }
      hit = hit || first <= last;
    }
    return hit;
  }
};

/** Any other disc: each pixel's ray against the disc's plane and radius. */
template <int D>
bool
pixelRow(const FaceRow<D>& row, int first, int last, const double* u, double nu, double r2)
{
  bool hit = false;
  for (int k = first; k <= last; ++k) {
    const double c = (k + 0.5) * row.scale - 1.0;
    const double nw = row.alpha + row.beta * c;
    if (!(nw * nu > 0.0)) // the plane is met behind the viewpoint, or never
      continue;
    const double lambda = nu / nw;
    double e2 = 0.0;
    for (int j = 0; j < D; ++j) {
      const double e = lambda * (row.w0[j] + (j == row.b0 ? c : 0.0)) - u[j];
      e2 += e * e;
    }
    if (e2 <= r2) {
      float& z = row.pixels[k];
      z = std::min(z, static_cast<float>(lambda * lambda * (row.w0w0 + c * c)));
      hit = true;
    }
  }
  return hit;
}

/** A disc as rasterise() sees it: offset u from the viewpoint (|u|^2 = u2), radius r (shrunk
 * near the viewpoint), largest axis a and its face own; and when its footprint is an ellipse
 * wholly on that face (the common case), the ellipse and the pixels [lo, hi] of its box. */
template <int D>
struct ViewedDisc {
  static constexpr int F = D - 1;
  double u[D], u2, r;
  int a, own;
  FaceEllipse<D> ellipse;
  int lo[F], hi[F];
};

/** The radius a disc of model radius \a radius is drawn with at squared distance u2 from the
 * viewpoint. A disc nearer to the viewpoint than its radius would span a whole hemisphere,
 * although the surface it stands for curves away within a radius: it is shrunk to a quarter of
 * its distance (it then spans at most 29 degrees; a half gave the same precision and recall on
 * the shared models, at a higher cost near the surface). */
inline double
drawnRadius(double radius, double u2)
{
  return std::min(radius, 0.25 * std::sqrt(u2));
}

/** Fills \a d for the disc at u (|u|^2 = u2) of model radius \a radius (normal n, nu = n.u) on a
 * cube map of R pixels a side; true when its footprint is an ellipse wholly on its own face. */
template <int D>
bool
viewDisc(int R, const double* u, double u2, double radius, const float* n, double nu, ViewedDisc<D>& d)
{
  constexpr int F = D - 1;
  std::copy(u, u + D, d.u);
  d.u2 = u2;
  d.r = drawnRadius(radius, u2);
  d.a = 0;
  for (int j = 1; j < D; ++j)
    if (std::abs(u[j]) > std::abs(u[d.a]))
      d.a = j;
  d.own = 2 * d.a + (u[d.a] < 0.0 ? 1 : 0);
  if (!(std::abs(u[d.a]) > d.r))
    return false;
  // In front of its own face's plane: is its footprint (an ellipse) wholly on that face?
  d.ellipse = FaceEllipse<D>(d.a, u[d.a] < 0.0 ? -1.0 : 1.0, u, n, nu, d.u2, d.r * d.r);
  double blo[F], bhi[F];
  if (!d.ellipse.bounds(blo, bhi))
    return false;
  for (int m = 0; m < F; ++m) {
    if (!(blo[m] > -1.0 && bhi[m] < 1.0))
      return false;
    d.lo[m] = 0;
    d.hi[m] = R - 1;
  }
  FaceEllipse<D>::narrow(R, blo, bhi, d.lo, d.hi);
  return true;
}

/** Draws disc \a d (viewDisc() true) into \a map, its ellipse's rows on its own face; calls
 * missed() when it covered no pixel centre. */
template <int D, typename Map, typename Missed>
void
drawViewed(Map& map, const ViewedDisc<D>& d, Missed&& missed)
{
  float* face = map.depth2.data() + static_cast<std::size_t>(d.own) * map.face_pixels;
  if (!d.ellipse.rasterise(map.resolution, d.lo, d.hi, face, map.span.data(), map.row.data()))
    missed();
}

} // namespace

} // namespace core
} // namespace pcl_astar
