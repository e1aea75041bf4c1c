/*
 * SPDX-License-Identifier: BSD-3-Clause
 *
 * Disc (splat) visibility: back samples' discs rasterised into a cube map, then a depth test.
 */
#include <pcl_astar/core/disc_visibility.h>

#include "disc_cube_map.h"

namespace pcl_astar {
namespace core {

namespace {

/** computeOnThreads: thread \a k's part, the query's \a own for thread 0, else entry k - 1 of
 * \a others, made ready for the query by \a ready. */
template <typename T, typename Ready>
T*
threadPart(int k, T& own, std::vector<T>& others, Ready ready)
{
  if (k == 0)
    return &own;
  T* part = &others[static_cast<std::size_t>(k - 1)];
  ready(*part);
  return part;
}

/** computeOnThreads' merge of the maps: pixels [p0, p1) of \a depth2 lowered to those of
 * \a other where they are nearer. */
inline void
lowerTo(std::vector<float>& depth2, const std::vector<float>& other, std::size_t p0, std::size_t p1)
{
  for (std::size_t p = p0; p < p1; ++p)
    depth2[p] = std::min(depth2[p], other[p]);
}

/** computeOnThreads: of the threads' nearest samples, the first of the least distance, as in one
 * pass. */
template <typename NearestT>
NearestT
firstOfLeast(const std::vector<NearestT>& parts)
{
  NearestT best;
  for (const NearestT& part : parts)
    if (part.d2 < best.d2 || (part.d2 == best.d2 && part.i < best.i))
      best = part;
  return best;
}

} // namespace

template <int D>
DiscVisibilityQuery<D>::DiscVisibilityQuery(const DiscModel<D>& model) : model_(model)
{}

template <int D>
std::size_t
DiscVisibilityQuery<D>::pixelOf(const Map& map, const double* u) const
{
  return pixelIndex<D>(map.resolution, map.face_pixels, u);
}

template <int D>
bool
DiscVisibilityQuery<D>::rasteriseFace(Map& map, int f, const int* lo, const int* hi, const double* u, double u2, const float* n, double nu, double r2)
{
  const int R = map.resolution;
  const int a = f >> 1;
  const double sigma = (f & 1) ? -1.0 : 1.0;
  const double scale = 2.0 / R;
  float* face = map.depth2.data() + static_cast<std::size_t>(f) * map.face_pixels;
  // The disc wholly in front of the face (its ball beyond the plane y_a = 0): its footprint is an
  // ellipse (FaceEllipse), rasterised over the rows of its bounding box within [lo, hi]; else
  // pixel by pixel (pixelRow).
  if (sigma * u[a] > std::sqrt(r2)) {
    const FaceEllipse<D> ellipse(a, sigma, u, n, nu, u2, r2);
    int flo[F], fhi[F];
    std::copy(lo, lo + F, flo);
    std::copy(hi, hi + F, fhi);
    double blo[F], bhi[F];
    if (ellipse.bounds(blo, bhi))
      FaceEllipse<D>::narrow(R, blo, bhi, flo, fhi);
    for (int m = 0; m < F; ++m)
      if (flo[m] > fhi[m])
        return false;
    return ellipse.rasterise(R, flo, fhi, face, map.span.data(), map.row.data());
  }
  const int b0 = faceAxis(a, 0);
  bool hit = false;
  // Rows: the face coordinates after the first (none in 2D).
  int idx[F];
  for (int m = 0; m < F; ++m)
    idx[m] = lo[m];
  for (;;) {
    // w0: the row's ray direction with first face coordinate 0.
    double w0[D];
    w0[a] = sigma;
    w0[b0] = 0.0;
    std::size_t row = 0, stride = static_cast<std::size_t>(R);
    double w0w0 = 1.0;
    for (int m = 1; m < F; ++m) {
      const double c = (idx[m] + 0.5) * scale - 1.0;
      w0[faceAxis(a, m)] = c;
      w0w0 += c * c;
      row += static_cast<std::size_t>(idx[m]) * stride;
      stride *= static_cast<std::size_t>(R);
    }
    // The ray w = w0 + c e_b0 meets the disc's plane at lambda = nu / (n.w), n.w = alpha + beta c.
    double alpha = 0.0;
    for (int j = 0; j < D; ++j)
      alpha += n[j] * w0[j];
    const FaceRow<D> line{w0, w0w0, alpha, n[b0], b0, scale, face + row};
    hit = pixelRow(line, lo[0], hi[0], u, nu, r2) || hit;
    int m = 1;
    while (m < F && idx[m] == hi[m]) {
      idx[m] = lo[m];
      ++m;
    }
    if (m >= F)
      break;
    ++idx[m];
  }
  return hit;
}

template <int D>
void
DiscVisibilityQuery<D>::rasterise(Map& map, std::size_t i, const double* u, double u2, double nu)
{
  ViewedDisc<D> d;
  const float* n = model_.data().normal(i);
  if (viewDisc<D>(map.resolution, u, u2, model_.radius(i), n, nu, d))
    drawViewed(map, d, [&] { markMissed(map, d.u, d.u2, d.r, d.a, d.own); });
  else
    rasteriseAcross(map, d.u, d.u2, d.r, d.a, d.own, n, nu);
}

template <int D>
void
DiscVisibilityQuery<D>::rasteriseAcross(Map& map, const double* u, double u2, double r, int a, int own, const float* n, double nu)
{
  // Any other disc (its ball reaches past its face, or its footprint is not an ellipse there):
  // each face it may reach, over the pixels of its ball's box there (on its own face only, when
  // the ball lies within that face's cone).
  const int R = map.resolution;
  int lo[F], hi[F];
  const double r2 = r * r;
  const bool inside_one_face = ballOnOwnFace<D>(R, u, r, a, lo, hi);
  bool hit = false;
  if (inside_one_face)
    hit = rasteriseFace(map, own, lo, hi, u, u2, n, nu, r2);
  else {
    for (int f = 0; f < 2 * D; ++f)
      if (pixelBox<D>(R, u, r, f, lo, hi))
        hit = rasteriseFace(map, f, lo, hi, u, u2, n, nu, r2) || hit;
  }
  if (!hit)
    markBetweenCentres(map, inside_one_face ? own : -1, lo, hi, u, u2);
}

template <int D>
void
DiscVisibilityQuery<D>::markMissed(Map& map, const double* u, double u2, double r, int a, int own)
{
  // The ball's box on its own face, and whether it lies there wholly, as rasterise() finds them.
  int lo[F], hi[F];
  const bool inside_one_face = ballOnOwnFace<D>(map.resolution, u, r, a, lo, hi);
  markBetweenCentres(map, inside_one_face ? own : -1, lo, hi, u, u2);
}

template <int D>
void
DiscVisibilityQuery<D>::markBetweenCentres(Map& map, int face, const int* lo, const int* hi, const double* u, double u2)
{
  // A disc between pixel centres hides, from its centre on, its own pixel, and when its bounding
  // box on its one face spans a few pixels (a disc seen edge-on, or far away), those too, so
  // that a row of such discs leaves no gap.
  const int R = map.resolution;
  const auto d2 = static_cast<float>(u2);
  float& own_pixel = map.depth2[pixelOf(map, u)];
  own_pixel = std::min(own_pixel, d2);
  if (face < 0)
    return;
  std::size_t count = 1;
  for (int m = 0; m < F; ++m)
    count *= static_cast<std::size_t>(hi[m] - lo[m] + 1);
  if (count > 4)
    return;
  float* pixels = map.depth2.data() + static_cast<std::size_t>(face) * map.face_pixels;
  forEachPixel<F>(R, lo, hi, [&](std::size_t pixel) { pixels[pixel] = std::min(pixels[pixel], d2); });
}

template <int D>
void
DiscVisibilityQuery<D>::setThreads(int threads)
{
  setThreads(threads, kParallelPoints);
}

template <int D>
void
DiscVisibilityQuery<D>::setThreads(int threads, std::size_t parallel_points)
{
  threads_ = std::max(1, threads);
  parallel_points_ = parallel_points;
}

template <int D>
void
DiscVisibilityQuery<D>::rasteriseRange(std::size_t b, std::size_t e, Map& back, Map* front, Nearest& near, std::vector<std::uint32_t>* near_front)
{
  // Pass 1 over points [b, e): the back discs (and with DiscOccluders::All the others, into
  // their own map); the front discs near the viewpoint listed in near_front (when not null).
  const PointData<D>& data = model_.data();
  const double near_limit = model_.nearFront() * model_.medianRadius();
  const double near_limit2 = near_limit * near_limit;
  // The back discs whose footprint is an ellipse on their own face (nearly all) are set up
  // (viewDisc: its coefficients, box and rows) a few at a time and then drawn: a disc's steps
  // wait on each other's square roots and divisions, and so, set up in a row, several discs
  // are in flight at once (a query took 5 to 7% less). Drawing order does not change a map.
  constexpr int kPending = 8;
  ViewedDisc<D> pending[kPending];
  int waiting = 0;
  auto drawPending = [&] {
    for (int k = 0; k < waiting; ++k) {
      const ViewedDisc<D>& d = pending[k];
      drawViewed(back, d, [&] { markMissed(back, d.u, d.u2, d.r, d.a, d.own); });
    }
    waiting = 0;
  };
  double u[D];
  for (std::size_t i = b; i < e; ++i) {
    const float* p = data.position(i);
    const float* nr = data.normal(i);
    double nu = 0.0, u2 = 0.0;
    for (int j = 0; j < D; ++j) {
      u[j] = static_cast<double>(p[j]) - x_[j];
      nu += nr[j] * u[j];
      u2 += u[j] * u[j];
    }
    if (u2 < near.d2 || (u2 == near.d2 && i < near.i)) {
      near.d2 = u2;
      near.back = nu < 0.0;
      near.i = i;
    }
    if (nu < 0.0 && u2 > 0.0) {
      ViewedDisc<D>& d = pending[waiting];
      if (viewDisc<D>(back.resolution, u, u2, model_.radius(i), nr, nu, d)) {
        if (++waiting == kPending)
          drawPending();
      }
      else
        rasteriseAcross(back, d.u, d.u2, d.r, d.a, d.own, nr, nu);
    }
    else if (nu > 0.0) {
      if (front != nullptr)
        rasterise(*front, i, u, u2, nu);
      if (near_front != nullptr && u2 < near_limit2)
        near_front->push_back(static_cast<std::uint32_t>(i));
    }
  }
  drawPending();
}

template <int D>
std::size_t
DiscVisibilityQuery<D>::testRange(std::size_t b, std::size_t e)
{
  // Pass 2 over points [b, e): each against the depth of its pixel: hidden by a back disc more
  // than touch * r in front of it, or (All) by another disc more than (touch + 2) * r in front.
  // Everything in locals: the visibility stores are bytes, which may alias any member.
  const PointData<D>& data = model_.data();
  const float* const pos = data.position(0);
  const float* const nrm = data.normal(0);
  const float* const radius = model_.radii();
  const std::uint32_t* const original = data.originalIndices();
  std::uint8_t* const mask = visible_.data();
  const DepthTest test = depthTest();
  double x[D];
  std::copy(x_, x_ + D, x);
  std::size_t visible = 0;
  double u[D];
  for (std::size_t i = b; i < e; ++i) {
    const float* p = pos + i * D;
    const float* nr = nrm + i * D;
    double nu = 0.0, u2 = 0.0;
    for (int j = 0; j < D; ++j) {
      u[j] = static_cast<double>(p[j]) - x[j];
      nu += nr[j] * u[j];
      u2 += u[j] * u[j];
    }
    if (!facesViewpoint(nu, u2))
      continue;
    if (test.template seen<D>(u, u2, radius[i])) {
      mask[original[i]] = 1;
      ++visible;
    }
  }
  return visible;
}

template <int D>
DepthTest
DiscVisibilityQuery<D>::depthTest() const
{
  // (The front map, when there is one, has the back map's resolution.)
  const bool near = !near_.start.empty();
  return {model_.subpixel(), back_.depth2.data(), front_.depth2.empty() ? nullptr : front_.depth2.data(),
          back_.resolution, back_.face_pixels, model_.touch(), model_.depthSlack(),
          near ? near_.disc.data() : nullptr, near ? near_.start.data() : nullptr,
          near ? near_.entry.data() : nullptr, near_.resolution, near_.face_pixels};
}

template <int D>
bool
DiscVisibilityQuery<D>::seen(const double* u, double u2, double radius) const
{
  return depthTest().template seen<D>(u, u2, radius);
}

template <int D>
bool
DiscVisibilityQuery<D>::seesPoint(const float* p, const float* n, double radius) const
{
  if (back_.depth2.empty())
    return false; // no query yet
  double u[D], nu = 0.0, u2 = 0.0;
  for (int j = 0; j < D; ++j) {
    u[j] = static_cast<double>(p[j]) - x_[j];
    nu += n[j] * u[j];
    u2 += u[j] * u[j];
  }
  return facesViewpoint(nu, u2) && seen(u, u2, radius);
}

template <int D>
void
DiscVisibilityQuery<D>::binNearFront()
{
  // The near front discs are few (those within nearFront() median radii): each is listed in
  // every pixel of a coarse map that its ball may reach, so that pass 2 tests a point's ray only
  // against the discs of its pixel.
  NearFront& nf = near_;
  for (const auto& part : extra_near_)
    nf.found.insert(nf.found.end(), part.begin(), part.end());
  // A median disc at the reach (k median radii) spans 2 / k radians, a pixel of a face of R
  // pixels pi / (2 R): pixels that wide hold about one such disc each.
  nf.resolution = static_cast<int>(std::clamp(std::ceil(M_PI / 4.0 * model_.nearFront()), 4.0, 256.0));
  nf.face_pixels = 1;
  for (int m = 0; m < F; ++m)
    nf.face_pixels *= static_cast<std::size_t>(nf.resolution);
  const std::size_t pixels = 2 * D * nf.face_pixels;
  nf.disc.resize(nf.found.size() * (2 * D + 2));
  nf.pairs.clear();
  std::size_t kept = 0;
  for (const std::uint32_t i : nf.found) {
    double* d = nf.disc.data() + kept * (2 * D + 2);
    const double r = nearDisc(i, d);
    if (r > 0.0) // (a hair wider than the ball: a ray on a pixel's edge may be filed in either)
      fileBall<D>(nf.resolution, nf.face_pixels, d, r * (1.0 + 1e-9) + 1e-12, kept++, nf.pairs);
  }
  binByPixel(nf.pairs, pixels, nf.start, nf.entry, nf.fill);
}

template <int D>
double
DiscVisibilityQuery<D>::nearDisc(std::size_t i, double* d) const
{
  const float* p = model_.data().position(i);
  const float* n = model_.data().normal(i);
  double nv = 0.0, v2 = 0.0;
  for (int j = 0; j < D; ++j) {
    d[j] = static_cast<double>(p[j]) - x_[j];
    d[D + j] = n[j];
    nv += n[j] * d[j];
    v2 += d[j] * d[j];
  }
  const double r = drawnRadius(model_.frontRadius(i), v2);
  if (!(r > 0.0))
    return 0.0; // cut away at a crease
  if (nv < DiscModel<D>::kNearFrontMinCos * std::sqrt(v2))
    return 0.0; // seen nearly edge-on: many pile up in the pixels of a wall's horizon
  d[2 * D] = nv;
  d[2 * D + 1] = r * r;
  return r;
}

template <int D>
std::size_t
DiscVisibilityQuery<D>::compute(const double* x)
{
  for (int j = 0; j < D; ++j)
    if (!std::isfinite(x[j]))
      throw std::invalid_argument("DiscVisibilityQuery: the viewpoint must be finite");
  std::copy(x, x + D, x_);
  const std::size_t n = model_.data().size();
  const bool all = model_.occluders() == DiscOccluders::All;
  back_.reset(model_.resolution());
  if (all)
    front_.reset(model_.resolution());
  else
    front_.depth2.clear();
  visible_.assign(n, 0);
  const bool near_front = model_.nearFront() > 0.0 && model_.medianRadius() > 0.0;
  near_.found.clear();
  near_.start.clear();
  const int t = n >= parallel_points_ ? threads_ : 1;
  if (t <= 1) {
    Nearest near;
    rasteriseRange(0, n, back_, all ? &front_ : nullptr, near, near_front ? &near_.found : nullptr);
    extra_near_.clear();
    if (near_front)
      binNearFront();
    nearest_d2_ = near.d2;
    nearest_back_ = near.back;
    num_visible_ = testRange(0, n);
    return num_visible_;
  }
  num_visible_ = computeOnThreads(t, all, near_front);
  return num_visible_;
}

template <int D>
std::size_t
DiscVisibilityQuery<D>::computeOnThreads(int t, bool all, bool near_front)
{
  const std::size_t n = model_.data().size();
  // One query on t threads: each rasterises the chunks of points it takes into its own maps, the
  // maps are merged by their minimum (exact, in any order), then each tests the chunks it takes.
  // The nearest sample is the first of the least distance over the threads' nearest, as in one
  // pass; the near front discs' order in their bins does not matter (any one hides): the result
  // is the sequential one.
  extra_back_.resize(static_cast<std::size_t>(t - 1));
  extra_front_.resize(all ? static_cast<std::size_t>(t - 1) : 0);
  extra_near_.resize(near_front ? static_cast<std::size_t>(t - 1) : 0);
  std::vector<Nearest> near(static_cast<std::size_t>(t));
  std::size_t visible = 0;
  const auto chunks = static_cast<std::int64_t>((n + kChunkPoints - 1) / kChunkPoints);
  const std::size_t pixels = back_.depth2.size();
#pragma omp parallel num_threads(t) reduction(+ : visible)
  {
#ifdef _OPENMP
    const int k = omp_get_thread_num(), got = omp_get_num_threads();
#else
    const int k = 0, got = 1;
#endif
    const int resolution = model_.resolution();
    std::vector<std::uint32_t>* found =
        near_front ? threadPart(k, near_.found, extra_near_, [](auto& f) { f.clear(); }) : nullptr;
    const auto reset = [resolution](Map& m) { m.reset(resolution); };
    Map* back = threadPart(k, back_, extra_back_, reset);
    Map* front = all ? threadPart(k, front_, extra_front_, reset) : nullptr;
    Nearest& mine = near[static_cast<std::size_t>(k)];
#pragma omp for schedule(dynamic, 1) nowait
    for (std::int64_t c = 0; c < chunks; ++c) {
      const std::size_t b = static_cast<std::size_t>(c) * kChunkPoints;
      rasteriseRange(b, std::min(n, b + kChunkPoints), *back, front, mine, found);
    }
#pragma omp barrier
    if (k == 0 && near_front)
      binNearFront(); // while the others merge
    const std::size_t p0 = pixels * static_cast<std::size_t>(k) / static_cast<std::size_t>(got);
    const std::size_t p1 = pixels * static_cast<std::size_t>(k + 1) / static_cast<std::size_t>(got);
    for (int o = 0; o + 1 < got; ++o) {
      lowerTo(back_.depth2, extra_back_[static_cast<std::size_t>(o)].depth2, p0, p1);
      if (all)
        lowerTo(front_.depth2, extra_front_[static_cast<std::size_t>(o)].depth2, p0, p1);
    }
#pragma omp barrier
#pragma omp for schedule(dynamic, 1)
    for (std::int64_t c = 0; c < chunks; ++c) {
      const std::size_t b = static_cast<std::size_t>(c) * kChunkPoints;
      visible += testRange(b, std::min(n, b + kChunkPoints));
    }
  }
  const Nearest best = firstOfLeast(near);
  nearest_d2_ = best.d2;
  nearest_back_ = best.back;
  return visible;
}
template class DiscVisibilityQuery<2>;
template class DiscVisibilityQuery<3>;

} // namespace core
} // namespace pcl_astar
