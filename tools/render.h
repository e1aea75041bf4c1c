/*
 * SPDX-License-Identifier: BSD-3-Clause
 *
 * A small software renderer for decompositions: shaded, z-buffered point splats coloured by
 * component, guards drawn on top as ringed markers, four views (iso, front, side, top) in one
 * PNG (libpng). It needs no display, no GPU and no VTK window, so it works on headless machines
 * and in CI.
 */
#pragma once

#include <png.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <cstdio>
#include <string>
#include <vector>

namespace pcl_astar {
namespace tools {

struct RenderPoint {
  float x, y, z;
  float nx, ny, nz; ///< 0,0,0 when unknown
  std::uint8_t r, g, b;
};

/** At most this many points are drawn. From about 560,000 on a splat is one pixel wide
 * (splatPoints), and every k-th point of a larger cloud gives nearly the same picture: at 10M
 * points the full list would be 280 MB. */
constexpr std::size_t kMaxDrawnPoints = 2000000;

/** The step between drawn points that keeps \a n points to at most kMaxDrawnPoints. */
inline std::size_t
drawStep(std::size_t n)
{
  return n <= kMaxDrawnPoints ? 1 : (n + kMaxDrawnPoints - 1) / kMaxDrawnPoints;
}

struct RenderGuard {
  float x, y, z;
  std::uint8_t r, g, b;
};

class Image {
public:
  Image(int w, int h) : w_(w), h_(h), rgb_(static_cast<std::size_t>(w) * h * 3, 255) {}
  int
  width() const
  {
    return w_;
  }
  int
  height() const
  {
    return h_;
  }
  void
  set(int x, int y, std::uint8_t r, std::uint8_t g, std::uint8_t b)
  {
    if (x < 0 || y < 0 || x >= w_ || y >= h_)
      return;
    std::uint8_t* p = &rgb_[(static_cast<std::size_t>(y) * w_ + x) * 3];
    p[0] = r;
    p[1] = g;
    p[2] = b;
  }
  const std::uint8_t*
  row(int y) const
  {
    return &rgb_[static_cast<std::size_t>(y) * w_ * 3];
  }
  /** Write as an 8-bit RGB PNG. Returns false (with a message) on failure. */
  bool
  writePng(const std::string& path, std::string& error) const
  {
    FILE* f = std::fopen(path.c_str(), "wb");
    if (!f) {
      error = "cannot open " + path + " for writing";
      return false;
    }
    png_structp png = png_create_write_struct(PNG_LIBPNG_VER_STRING, nullptr, nullptr, nullptr);
    png_infop info = png ? png_create_info_struct(png) : nullptr;
    if (!png || !info) {
      std::fclose(f);
      error = "libpng could not start";
      return false;
    }
    if (setjmp(png_jmpbuf(png))) {
      png_destroy_write_struct(&png, &info);
      std::fclose(f);
      error = "libpng failed while writing " + path;
      return false;
    }
    png_init_io(png, f);
    png_set_IHDR(png, info, static_cast<png_uint_32>(w_), static_cast<png_uint_32>(h_), 8,
                 PNG_COLOR_TYPE_RGB, PNG_INTERLACE_NONE, PNG_COMPRESSION_TYPE_DEFAULT,
                 PNG_FILTER_TYPE_DEFAULT);
    png_write_info(png, info);
    for (int y = 0; y < h_; ++y)
      png_write_row(png, const_cast<png_bytep>(row(y)));
    png_write_end(png, nullptr);
    png_destroy_write_struct(&png, &info);
    const bool ok = std::fclose(f) == 0;
    if (!ok)
      error = "failed to finish " + path;
    return ok;
  }

private:
  int w_, h_;
  std::vector<std::uint8_t> rgb_;
};

/** One view's projection: a rotation R (rows: screen right, screen up, towards the viewer)
 * and the fit of the points and the guards into the tile [ox, ox + size) x [oy, oy + size). */
struct ViewFrame {
  const std::array<std::array<double, 3>, 3>& R;
  int ox, oy, size;
  double cu = 0.0, cv = 0.0, scale = 1.0;

  /** Screen position (px, py) and depth d (larger: nearer the viewer) of (x, y, z). */
  void
  project(double x, double y, double z, double& px, double& py, double& d) const
  {
    const double u = R[0][0] * x + R[0][1] * y + R[0][2] * z;
    const double v = R[1][0] * x + R[1][1] * y + R[1][2] * z;
    d = R[2][0] * x + R[2][1] * y + R[2][2] * z;
    px = ox + size / 2.0 + (u - cu) * scale;
    py = oy + size / 2.0 - (v - cv) * scale;
  }

  /** Whether pixel (x, y) lies in the tile. */
  bool
  inTile(int x, int y) const
  {
    return x >= ox && y >= oy && x < ox + size && y < oy + size;
  }

  /** The extent of the points and the guards, centred, with a margin of 6% of the tile and at
   * least \a marker_radius pixels, so that a guard at the edge keeps its whole marker. */
  void
  fit(const std::vector<RenderPoint>& pts,
      const std::vector<RenderGuard>& guards,
      double marker_radius)
  {
    double umin = INFINITY, umax = -INFINITY, vmin = INFINITY, vmax = -INFINITY;
    const auto extend = [&](double x, double y, double z) {
      if (!std::isfinite(x) || !std::isfinite(y) || !std::isfinite(z))
        return;
      const double u = R[0][0] * x + R[0][1] * y + R[0][2] * z;
      const double v = R[1][0] * x + R[1][1] * y + R[1][2] * z;
      umin = std::min(umin, u);
      umax = std::max(umax, u);
      vmin = std::min(vmin, v);
      vmax = std::max(vmax, v);
    };
    for (const auto& p : pts)
      extend(p.x, p.y, p.z);
    for (const auto& g : guards)
      extend(g.x, g.y, g.z);
    const double span = std::max({umax - umin, vmax - vmin, 1e-12});
    const double margin = std::max(0.06 * size, marker_radius + 1.0);
    scale = (size - 2 * margin) / span;
    cu = 0.5 * (umin + umax);
    cv = 0.5 * (vmin + vmax);
  }
};

/** The radius in pixels of a guard's marker in a tile \a size pixels wide. */
inline double
markerRadius(int size)
{
  return std::max(4.0, size / 90.0);
}

/** The points as z-buffered discs about a sample spacing wide on screen, shaded by a headlight. */
inline void
splatPoints(Image& img, const ViewFrame& view, const std::vector<RenderPoint>& pts)
{
  const int size = view.size;
  const double radius = std::clamp(1.1 * size / std::sqrt(static_cast<double>(pts.size()) / 2.0),
                                   1.0, 6.0);
  const int ri = static_cast<int>(std::ceil(radius));
  std::vector<double> depth(static_cast<std::size_t>(size) * size, -INFINITY);
  const auto& R = view.R;
  for (const auto& p : pts) {
    double px, py, d;
    view.project(p.x, p.y, p.z, px, py, d);
    double shade = 0.85;
    const double nlen = std::sqrt(p.nx * p.nx + p.ny * p.ny + p.nz * p.nz);
    if (nlen > 0) {
      const double nz = (R[2][0] * p.nx + R[2][1] * p.ny + R[2][2] * p.nz) / nlen;
      shade = 0.35 + 0.65 * std::abs(nz);
    }
    const auto r = static_cast<std::uint8_t>(std::min(255.0, p.r * shade));
    const auto g = static_cast<std::uint8_t>(std::min(255.0, p.g * shade));
    const auto b = static_cast<std::uint8_t>(std::min(255.0, p.b * shade));
    for (int dy = -ri; dy <= ri; ++dy)
      for (int dx = -ri; dx <= ri; ++dx) {
        if (dx * dx + dy * dy > radius * radius)
          continue;
        const int x = static_cast<int>(px) + dx, y = static_cast<int>(py) + dy;
        if (!view.inTile(x, y))
          continue;
        double& z = depth[static_cast<std::size_t>(y - view.oy) * size + (x - view.ox)];
        if (d > z) {
          z = d;
          img.set(x, y, r, g, b);
        }
      }
  }
}

/** Each guard on top: a black ring, a white ring, its component's colour inside. */
inline void
drawGuards(Image& img, const ViewFrame& view, const std::vector<RenderGuard>& guards)
{
  const double R0 = markerRadius(view.size);
  const int rr = static_cast<int>(std::ceil(R0));
  for (const auto& gd : guards) {
    double px, py, d;
    view.project(gd.x, gd.y, gd.z, px, py, d);
    for (int dy = -rr; dy <= rr; ++dy)
      for (int dx = -rr; dx <= rr; ++dx) {
        const double q = std::sqrt(static_cast<double>(dx * dx + dy * dy));
        if (q > R0)
          continue;
        const int x = static_cast<int>(px) + dx, y = static_cast<int>(py) + dy;
        if (!view.inTile(x, y))
          continue;
        if (q > R0 - 1.5)
          img.set(x, y, 0, 0, 0);
        else if (q > R0 - 2.5)
          img.set(x, y, 255, 255, 255);
        else
          img.set(x, y, gd.r, gd.g, gd.b);
      }
  }
}

/** Render one view into the tile [ox, ox + size) x [oy, oy + size) of img: the points, the
 * guards over them, the tile's border. R: rows screen right, screen up, towards the viewer. */
inline void
renderView(Image& img,
           int ox,
           int oy,
           int size,
           const std::array<std::array<double, 3>, 3>& R,
           const std::vector<RenderPoint>& pts,
           const std::vector<RenderGuard>& guards)
{
  if (pts.empty())
    return;
  ViewFrame view{R, ox, oy, size};
  view.fit(pts, guards, markerRadius(size));
  splatPoints(img, view, pts);
  drawGuards(img, view, guards);
  for (int i = 0; i < size; ++i) {
    img.set(ox + i, oy, 200, 200, 200);
    img.set(ox + i, oy + size - 1, 200, 200, 200);
    img.set(ox, oy + i, 200, 200, 200);
    img.set(ox + size - 1, oy + i, 200, 200, 200);
  }
}

/** Four views in a 2 x 2 grid: iso (from +x -y +z), front (along +y), side (along -x),
 * top (along -z). */
inline Image
renderDecomposition(const std::vector<RenderPoint>& pts,
                    const std::vector<RenderGuard>& guards,
                    int tile = 480)
{
  Image img(2 * tile, 2 * tile);
  const double a = 35.0 * M_PI / 180.0, e = 25.0 * M_PI / 180.0;
  // Iso: right = (cos a, sin a, 0); towards viewer = (sin a cos e, -cos a cos e, sin e).
  const std::array<double, 3> right{std::cos(a), std::sin(a), 0.0};
  const std::array<double, 3> view{std::sin(a) * std::cos(e), -std::cos(a) * std::cos(e),
                                   std::sin(e)};
  const std::array<double, 3> up{view[1] * right[2] - view[2] * right[1],
                                 view[2] * right[0] - view[0] * right[2],
                                 view[0] * right[1] - view[1] * right[0]};
  renderView(img, 0, 0, tile, {right, up, view}, pts, guards);
  renderView(img, tile, 0, tile, {{{1, 0, 0}, {0, 0, 1}, {0, -1, 0}}}, pts, guards); // front
  renderView(img, 0, tile, tile, {{{0, 1, 0}, {0, 0, 1}, {1, 0, 0}}}, pts, guards);  // side
  renderView(img, tile, tile, tile, {{{1, 0, 0}, {0, 1, 0}, {0, 0, 1}}}, pts, guards); // top
  return img;
}

} // namespace tools
} // namespace pcl_astar
