/*
 * SPDX-License-Identifier: BSD-3-Clause
 */
#pragma once

#include <pcl_astar/core/neighbours.h>
#include <pcl_astar/core/point_data.h>
#include <pcl_astar/core/visibility.h>
#include <pcl_astar/pcl_astar_core_export.h>

#include <cmath>
#include <cstddef>
#include <cstdint>
#include <limits>
#include <vector>

namespace pcl_astar {
namespace core {

struct DepthTest; // disc_visibility.cpp

/** Which discs hide points. */
enum class DiscOccluders : std::uint8_t {
  /** The back discs only (their normal faces the viewpoint), as the back points of
   * epsilon-visibility: enough for a closed surface seen from inside. */
  Back,
  /** The others too, into a second map with a slack of two more radii: a hole in the
   * back discs is then covered by the surface the ray left through. Higher precision
   * (bench_exact_visibility), several times the time of a query. */
  All
};

/** \brief The occluders of disc (splat) visibility: every sample an oriented disc (a segment in
 * 2D) on its tangent plane, of a radius that follows the local spacing.
 *
 * Point k's radius is scale times the distance to its neighbour-th nearest neighbour. The
 * defaults were measured against exact mesh visibility on the shared models
 * (bench_exact_visibility, docs/benchmarks.md). Dimensions 2 and 3.
 */
template <int D>
class PCL_ASTAR_CORE_EXPORTS DiscModel
{
public:
  static_assert(D == 2 || D == 3, "disc visibility is implemented in 2D and 3D");
  /** Radius scale of a regular sampling (times the distance to the 6th neighbour). */
  static constexpr double kDefaultScale = 0.75;
  /** Default neighbour rank of the radius rule. */
  static constexpr std::size_t kDefaultNeighbour = 6;
  /** Default touch factor: discs within this many own radii of a target do not hide it. */
  static constexpr double kDefaultTouch = 0.5;
  /** Default reach of the near front occluders, in median radii (setNearFront). */
  static constexpr double kDefaultNearFront = 60.0;
  /** Default of setSubpixel: the bilinear depth test. */
  static constexpr bool kDefaultSubpixel = true;
  /** Neighbours' tangent planes at a smaller angle than this sine to a disc's (10 degrees) do
   * not cut its front radius (frontRadius). */
  static constexpr double kCreaseSin = 0.17;
  /** Near front discs seen more nearly edge-on than this cosine (78.5 degrees from their normal)
   * do not hide: they pile up in the pixels along a wall's horizon, and hid almost nothing the
   * others do not (bench_exact_visibility, docs/benchmarks.md). */
  static constexpr double kNearFrontMinCos = 0.2;

  /** \brief Radii from the data: scale times the distance to the neighbour-th nearest point
   * (from \a nb, which must list at least that many, or all other points). Scale 0 (the
   * default): scaleFromSampling(nb).
   * \throws std::invalid_argument for a negative or non-finite scale, a neighbour rank of 0,
   * or neighbours of another cloud */
  DiscModel(const PointData<D>& data,
            const Neighbours& nb,
            double scale = 0.0,
            std::size_t neighbour = kDefaultNeighbour);
  /** \brief The radius scale the sampling calls for. Discs must cover the surface without
   * holes: a regular sampling (mesh vertices, scanner grids) needs kDefaultScale, a random one
   * (uniform samples of an area) has larger gaps for the same spacing and needs 1.0. In 3D the
   * median ratio of the nearest to the 6th-nearest neighbour distance tells them apart: 0.50 to
   * 0.71 on the vertices of the shared models, 0.36 on uniform random samples of them; the scale
   * goes from 1.0 at 0.40 to kDefaultScale at 0.50, linearly. In 2D: kDefaultScale. */
  static double
  scaleFromSampling(const Neighbours& nb);
  /** The radius scale in use (0 when the radii were given). */
  double
  scale() const
  {
    return scale_;
  }
  /** \brief Radii given per point, in input order (finite, >= 0).
   * \throws std::invalid_argument for a wrong count or a negative or non-finite radius */
  DiscModel(const PointData<D>& data, const std::vector<float>& radii);

  /** The points. */
  const PointData<D>&
  data() const
  {
    return data_;
  }
  /** Radius of the point at storage position i. */
  float
  radius(std::size_t i) const
  {
    return radius_[i];
  }
  /** \brief Radius of the point at storage position i as a near front occluder (nearFront()):
   * its radius, cut where the disc would pass to the inner side of a neighbour's tangent plane
   * (one at a sine of at least kCreaseSin to its own, meeting it on the neighbour's side): at a
   * crease or in a valley seen from outside the disc's rim would stand inside the shape. With
   * radii given: the radius. */
  float
  frontRadius(std::size_t i) const
  {
    return front_radius_.empty() ? radius_[i] : front_radius_[i];
  }
  /** The radii, in storage order (size() of them). */
  const float*
  radii() const
  {
    return radius_.data();
  }
  /** Median radius. */
  double
  medianRadius() const
  {
    return median_radius_;
  }
  /** \brief Pixels along each side of a cube-map face (of the square's sides in 2D). Chosen
   * from the data: a pixel about as wide, seen from half the diagonal, as the median disc. */
  int
  resolution() const
  {
    return resolution_;
  }
  /** \throws std::invalid_argument outside [4, 4096] in 3D, [4, 2^20] in 2D */
  void
  setResolution(int pixels);
  /** How many own radii in front of a target a disc may be and still not hide it (default 0.5). */
  double
  touch() const
  {
    return touch_;
  }
  /** \throws std::invalid_argument for a negative or non-finite factor */
  void
  setTouch(double factor);
  /** \brief A length added to the touch slack of every point (default 0): discs within
   * touch() own radii plus this length in front of a target do not hide it. The depth
   * tolerance of surface splatting's epsilon-z-buffer (Zwicker et al. 2001): on a noisy scan, a
   * few noise levels, so that the points of the same surface, scattered across it by the noise,
   * do not hide each other. */
  double
  depthSlack() const
  {
    return depth_slack_;
  }
  /** \throws std::invalid_argument for a negative or non-finite length */
  void
  setDepthSlack(double length);
  /** Which discs hide points (default Back). */
  DiscOccluders
  occluders() const
  {
    return occluders_;
  }
  /** Which discs hide points. */
  void
  setOccluders(DiscOccluders o)
  {
    occluders_ = o;
  }
  /** \brief Front discs within this many median radii of the viewpoint (default
   * kDefaultNearFront; 0: none) hide the points more than touch() + 2 of their own radii behind
   * them, besides the back discs: a ray from a viewpoint near the surface (a guard in a leg or
   * a finger) that leaves through the wall next to it is stopped there. Each such disc has its
   * frontRadius(), is tested exactly, ray against disc, not rasterised, and is left out when
   * seen more nearly edge-on than kNearFrontMinCos. */
  double
  nearFront() const
  {
    return near_front_;
  }
  /** \throws std::invalid_argument for a negative or non-finite distance */
  void
  setNearFront(double median_radii);
  /** \brief Whether a point is tested against the back discs' depth at the four pixel
   * centres around its direction, weighted bilinearly (seen when the centres that see it weigh
   * at least one half), rather than at its own pixel's centre alone: a shadow's edge then falls
   * between pixel centres where the depths change, not at a pixel's border. Default on
   * (kDefaultSubpixel): on the shared models' viewpoints it raises precision and recall alike
   * (docs/benchmarks.md). */
  bool
  subpixel() const
  {
    return subpixel_;
  }
  /** Sets subpixel(). */
  void
  setSubpixel(bool on)
  {
    subpixel_ = on;
  }

private:
  void
  init();
  /** front_radius_ from the neighbours (frontRadius). */
  void
  frontRadii(const Neighbours& nb);

  const PointData<D>& data_;
  std::vector<float> radius_; ///< storage order
  std::vector<float> front_radius_; ///< storage order; empty: the radii
  double median_radius_ = 0.0;
  double scale_ = 0.0;
  int resolution_ = 64;
  double touch_ = kDefaultTouch;
  double depth_slack_ = 0.0;
  DiscOccluders occluders_ = DiscOccluders::Back;
  double near_front_ = kDefaultNearFront;
  bool subpixel_ = kDefaultSubpixel;
};

/** \brief Disc visibility from a viewpoint: p is visible from x when p is not a back point of x
 * (its normal faces away from x, as in Lien 2007, Definition 3.4) and the segment from x to p
 * crosses no back disc more than touch() * r_p in front of p, nor a front disc within
 * DiscModel::nearFront() median radii of x more than (touch() + 2) * r_p in front of it
 * (DiscOccluders::All: nor any other disc, rasterised).
 *
 * This is epsilon-visibility (Definition 3.7) with the epsilon-view buckets replaced by
 * the exact footprints of the back samples' discs: a coarsely sampled far wall still hides
 * what is behind it, and a near back point hides only what its disc covers. One query is two
 * passes over the points: the back discs are rasterised into a cube map (pixel centres cast
 * against each disc's plane, the nearest kept; a disc that covers no pixel centre marks the
 * pixel of its centre), then each other point is tested against the depth of its pixel, and
 * its ray against the few front discs near x listed in its pixel of a coarse map.
 *
 * One object per thread; the DiscModel must outlive it. The result is the same on every
 * platform and for any thread count (setThreads).
 */
template <int D>
class PCL_ASTAR_CORE_EXPORTS DiscVisibilityQuery : public VisibilityResult
{
public:
  /** A query over \a model's discs. */
  explicit DiscVisibilityQuery(const DiscModel<D>& model);
  /** Fewer points than this: one thread (the threads' maps cost more than they save). */
  static constexpr std::size_t kParallelPoints = 16384;

  /** \brief Threads one query may use (default 1; at least 1). From 16,384 points a query
   * splits both passes by points, each thread into its own depth maps, merged by their minimum:
   * the result is the same for any count. A query run inside a parallel region stays on its
   * thread (OpenMP's nested regions are off by default). */
  void
  setThreads(int threads);
  /** \brief The same, splitting from \a parallel_points points on (kParallelPoints above): a
   * caller with nothing else for the other threads to do may split a smaller query. */
  void
  setThreads(int threads, std::size_t parallel_points);

  /** \brief The visible set of viewpoint x (D finite coordinates).
   * \return the number of visible points
   * \throws std::invalid_argument for a non-finite viewpoint */
  std::size_t
  compute(const double* x);

  /** \brief After compute(): whether a point that is not one of the model's (\a p, its unit
   * normal \a n, D floats each) is visible from the same viewpoint under the same rule, its
   * touch slack taken as that of a disc of radius \a radius. Labels a denser sampling of the
   * surface from its subsample's discs. */
  bool
  seesPoint(const float* p, const float* n, double radius) const;

  /** The disc model. */
  const DiscModel<D>&
  model() const
  {
    return model_;
  }

private:
  static constexpr int F = D - 1; ///< coordinates on a face
  /** A cube map (a square's sides in 2D) of squared depths, 2D faces of resolution^(D-1). */
  struct Map {
    int resolution = 0;
    std::size_t face_pixels = 0;
    std::vector<float> depth2;
    std::vector<int> span;   ///< scratch of the rasteriser: per row, its first and last pixel
    std::vector<double> row; ///< scratch of the rasteriser: per row, n.w and |w|^2 at its start
    void
    reset(int r)
    {
      resolution = r;
      face_pixels = 1;
      for (int m = 0; m < F; ++m)
        face_pixels *= static_cast<std::size_t>(r);
      depth2.assign(2 * D * face_pixels, std::numeric_limits<float>::infinity());
      span.resize(2 * static_cast<std::size_t>(r));
      row.resize(2 * static_cast<std::size_t>(r));
    }
  };
  /** The face and pixel of direction u (not zero) in \a map. */
  std::size_t
  pixelOf(const Map& map, const double* u) const;
  /** Rasterise the disc at storage position i (u = p_i - x, u2 = |u|^2, nu = n_i . u) into
   * \a map. */
  void
  rasterise(Map& map, std::size_t i, const double* u, double u2, double nu);
  /** rasterise() for a disc whose footprint is not an ellipse wholly on its own face: radius r
   * (as drawn), |u|^2 = u2, largest axis a, its face own, normal n. */
  void
  rasteriseAcross(Map& map, const double* u, double u2, double r, int a, int own, const float* n, double nu);
  /** A disc that covered no pixel centre: its own pixel, and on its one \a face (-1: it
   * straddles faces) the pixels [lo, hi] when they are at most four. */
  void
  markBetweenCentres(Map& map, int face, const int* lo, const int* hi, const double* u, double u2);
  /** markBetweenCentres() for a disc of radius r at u (|u|^2 = u2; largest axis a, its face own)
   * that covered no pixel centre, with the box of its ball (the pixels it may reach). */
  void
  markMissed(Map& map, const double* u, double u2, double r, int a, int own);
  /** Rasterise into face f of \a map the pixels [lo, hi] (per face coordinate); true when one
   * was hit. */
  bool
  rasteriseFace(Map& map, int f, const int* lo, const int* hi, const double* u, double u2, const float* n, double nu, double r2);

  /** The front discs near the viewpoint (DiscModel::nearFront()), binned by the pixels of a
   * coarse cube map their footprints may reach, for an exact ray-disc test in pass 2. */
  struct NearFront {
    int resolution = 0;
    std::size_t face_pixels = 0;
    std::vector<std::uint32_t> found;  ///< storage positions found by pass 1
    std::vector<double> disc;          ///< per disc: offset from x (D), normal (D), n.offset, r^2
    std::vector<std::uint32_t> start;  ///< per pixel: first entry (one more at the end)
    std::vector<std::uint32_t> entry;  ///< disc numbers, by pixel
    std::vector<std::uint64_t> pairs;  ///< scratch: (pixel << 32) | disc
    std::vector<std::uint32_t> fill;   ///< scratch: next entry per pixel
  };
  /** Bin the discs of near_.found (and the other threads' finds) on the coarse map. */
  void
  binNearFront();
  /** The record of near front disc i (storage position) into \a d (2 D + 2 doubles); its radius
   * for the test, 0 when it is left out. */
  double
  nearDisc(std::size_t i, double* d) const;
  /** The sample nearest to the viewpoint among some points: squared distance, back point. */
  struct Nearest {
    double d2 = std::numeric_limits<double>::infinity();
    bool back = false;
    std::size_t i = 0; ///< its storage position (equal distances: the first)
  };
  /** Pass 1 over storage positions [b, e) into \a back (and \a front, when not null). */
  void
  rasteriseRange(std::size_t b, std::size_t e, Map& back, Map* front, Nearest& near, std::vector<std::uint32_t>* near_front);
  /** The depth test of pass 2 for u = p - x (nu = n.u >= 0), of touch radius \a radius. */
  bool
  seen(const double* u, double u2, double radius) const;
  /** The depth maps and touch factor of the last query, for the depth test. */
  DepthTest
  depthTest() const;
  /** Pass 2 over storage positions [b, e): marks visible_, returns how many are visible. */
  std::size_t
  testRange(std::size_t b, std::size_t e);
  /** compute() on \a t threads (the maps reset, x_ set): both passes over chunks of
   * kChunkPoints points handed out as the threads ask, the per-thread maps merged by their
   * minimum (exact, in any order); the front map with \a all, the near front discs with
   * \a near_front. Returns how many are visible. */
  std::size_t
  computeOnThreads(int t, bool all, bool near_front);
  /** The points of one chunk of a pass on several threads: the back discs crowd in some parts
   * of the storage order, so that halves split the work unevenly (1.5 times one thread's speed
   * on two, on the skull's guards). */
  static constexpr std::size_t kChunkPoints = 2048;

  const DiscModel<D>& model_;
  double x_[D] = {};
  int threads_ = 1;
  std::size_t parallel_points_ = kParallelPoints;
  Map back_;  ///< the back discs
  Map front_; ///< the other discs
  NearFront near_;
  std::vector<std::vector<std::uint32_t>> extra_near_; ///< the other threads' near front discs
  std::vector<Map> extra_back_, extra_front_; ///< the other threads' maps of one query
};

extern template class DiscModel<2>;
extern template class DiscModel<3>;
extern template class DiscVisibilityQuery<2>;
extern template class DiscVisibilityQuery<3>;

} // namespace core
} // namespace pcl_astar
