/*
 * SPDX-License-Identifier: BSD-3-Clause
 *
 * The input policy of a decomposition, as one library call: from a loaded cloud to the points
 * and outward normals the decomposition takes, and a report of which rule was used and why.
 */
#pragma once

#include <pcl_astar/core/decomposition_options.h>
#include <pcl_astar/normal_orientation.h>
#include <pcl_astar/outliers.h>
#include <pcl_astar/pcl_astar_export.h>
#include <pcl_astar/single_view.h>
#include <pcl_astar/star_decomposition.h>
#include <pcl_astar/subsample.h>

#include <pcl/point_cloud.h>
#include <pcl/point_types.h>

#include <Eigen/Core>
#include <Eigen/Geometry>

#include <cstddef>
#include <cstdint>
#include <functional>
#include <stdexcept>
#include <string>
#include <vector>

namespace pcl_astar {

/** \brief Where the normals the decomposition takes come from. */
enum class NormalRule {
  Auto,     ///< chosen from the input (prepareInput's rule; never the rule in effect)
  Keep,     ///< the given normals as they are (refused when they look inward)
  Flip,     ///< the given normals, all reversed
  Orient,   ///< the given normals' signs made consistent and outward
  Estimate, ///< estimated (PCA) and oriented outward
  Viewpoint ///< turned toward the sensor (estimated first when none are given): a single view
};

/** The rule's name: "auto", "keep", "flip", "orient", "estimate" or "viewpoint". */
PCL_ASTAR_EXPORTS const char*
toString(NormalRule rule);
/** The rule named \a name into \a rule; false (rule unchanged) for another name. */
PCL_ASTAR_EXPORTS bool
fromString(const std::string& name, NormalRule& rule);

/** \brief Why the rule in effect was chosen. */
enum class NormalReason {
  Default,        ///< NormalRule::Auto with given normals whose signs agree and look outward: kept
  Requested,      ///< the rule was asked for
  ViewpointGiven, ///< NormalRule::Auto, no normals, a sensor position given
  Organized,      ///< NormalRule::Auto, no normals, an organized cloud: one view from its sensor
  SensorPose,     ///< NormalRule::Auto, no normals, the cloud's VIEWPOINT is set
  LookedInward,   ///< NormalRule::Auto with given normals that look inward: flipped
  MixedSigns,     ///< NormalRule::Auto with given normals whose signs disagree: oriented
  SingleView,     ///< NormalRule::Auto, estimated normals that nearly all face the sensor
  NoNormals       ///< NormalRule::Auto without normals and without a sensor: estimated, oriented
};

/** \brief A loaded cloud, as prepareInput() takes it. */
struct InputCloud {
  pcl::PointCloud<pcl::PointNormal>::Ptr points; ///< every point; normals zero when none given
  bool has_normals = false;                       ///< the file gave normals
  bool organized = false;                         ///< an organized (width x height) cloud
  Eigen::Vector4f origin = Eigen::Vector4f::Zero();               ///< the sensor's position
  Eigen::Quaternionf orientation = Eigen::Quaternionf::Identity(); ///< the sensor's orientation
  std::string name = "the input"; ///< how messages name it (a file name)
};

/** \brief The options of prepareInput(), with their defaults and (validate()) their ranges. The
 * names of the tool's flags are in brackets. */
struct PCL_ASTAR_EXPORTS InputOptions {
  /** Clouds with more finite points are decomposed through a subsample of this many by
   * default, and every point is labelled from it: a 1M-point armadillo without normals takes
   * 7.0 to 7.6 s end to end and 254 MB, with 29 guards and 7 more for points no subsample guard
   * sees (docs/benchmarks.md, "Large clouds"). */
  static constexpr std::size_t kDefaultMaxPoints = 250000;

  NormalRule normals = NormalRule::Auto; ///< (-normals)
  int dim = 0;             ///< 2 or 3; 0 (-dim auto): 2 when every point has one z (-dim)
  int normal_k = 16;       ///< neighbours of the normal estimate, [3, 1000] (-normal-k)
  int threads = 0;         ///< 0: all hardware threads; results do not depend on it
  bool given_viewpoint = false; ///< the sensor is \a viewpoint, not the cloud's VIEWPOINT
  Eigen::Vector3f viewpoint = Eigen::Vector3f::Zero(); ///< (-viewpoint), with given_viewpoint
  double voxel = 0.0; ///< decompose one point per voxel of this size, >= 0 (0: off) (-voxel)
  /** Decompose a subsample of this many points when there are more (0: every point; else at
   * least 100) (-max-points). Ignored with a voxel. */
  std::size_t max_points = kDefaultMaxPoints;
  pcl::StarSubsampleRule subsample = pcl::StarSubsampleRule::Spread; ///< (-subsample)
  std::uint64_t seed = 1; ///< the random subsample's seed
  /** Find isolated points (findOutliers, by position, before any normal is estimated or
   * oriented), leave them out of the points decomposed and give them label 0 (-outliers
   * on|off). */
  bool outliers = true;
  /** The tests of that search (its threads are \a threads). */
  OutlierOptions outlier;
  /** Called at the start of each phase of the normal estimation, with its name. */
  std::function<void(const char*)> progress;

  /** \throws core::OptionError (a std::invalid_argument) naming the first option out of
   * range */
  void
  validate() const;
};

/** \brief The points and normals a decomposition takes, and how they came to be. */
struct PreparedInput {
  NormalRule normals = NormalRule::Keep; ///< the rule in effect (never Auto)
  NormalReason reason = NormalReason::Default; ///< why that rule
  std::string reason_text; ///< the reason in words, for the log and the JSON ("default", ...)
  bool has_normals = false;  ///< the input came with normals
  bool auto_normals = false; ///< the rule was chosen (NormalRule::Auto)
  bool estimating = false;   ///< normals are estimated (none given, or Estimate)
  int dim = 3;               ///< the dimension decided
  Eigen::Vector3f viewpoint = Eigen::Vector3f::Zero(); ///< the sensor (given, or the VIEWPOINT)
  pcl::PointCloud<pcl::PointNormal>::Ptr cloud; ///< every input point, with its normal
  pcl::PointCloud<pcl::PointNormal>::Ptr work;  ///< the points to decompose: cloud, or a subsample
  /** Per point of cloud, its nearest point of work, when the normals were carried from a
   * subsample (else empty): StarDecomposition::labelCloud reuses it. */
  std::vector<std::uint32_t> nearest_work;
  OrientationReport orientation; ///< what the estimation or orientation did
  /** NormalRule::Auto with given normals: the orientation run on a copy of them to see
   * whether their signs agree (OrientationReport::inputDisagreement against disagreement). */
  OrientationReport sign_check;
  bool sign_checked = false;      ///< sign_check ran
  double sign_check_seconds = 0.0; ///< its time
  bool mst_ran = false;          ///< the spanning-tree orientation ran
  SingleViewEvidence view;       ///< the single-view check (when view_checked)
  bool view_checked = false;     ///< NormalRule::Auto on estimated 3D normals: checked
  double subsample_seconds = 0.0; ///< the subsample's time
  double normals_seconds = 0.0;   ///< the estimation's or orientation's time
  double transfer_seconds = 0.0;  ///< the normals' transfer to every point
  bool outliers_checked = false;   ///< InputOptions::outliers: the search ran
  OutlierReport outlier_report;    ///< what it found
  /** Indices in cloud of the isolated points (ascending): not in work, label 0. Their normals
   * are zero when normals are estimated; given ones are kept. */
  std::vector<std::uint32_t> outliers;
  /** When work is the points of cloud other than the outliers (no subsample), per point of
   * work its index in cloud (else empty). */
  std::vector<std::uint32_t> work_index;
  bool subsample_taken = false; ///< work is a subsample (-voxel, -max-points)

  /** Whether a subsample is decomposed. */
  bool
  subsampled() const
  {
    return subsample_taken;
  }
};

/** \brief What prepareInput() throws for an input it cannot prepare: the message names the
 * problem and what to do. */
struct InputError : std::runtime_error {
  using std::runtime_error::runtime_error;
};

/** \brief The input policy of pcl_astar_decomp, as a library call: chooses the normal rule
 * (NormalRule::Auto: given normals kept, or flipped when they look inward; without normals,
 * toward the sensor for organized clouds and clouds with a VIEWPOINT, else estimated and
 * oriented outward), checks what can be estimated, decides the dimension, finds isolated
 * points (InputOptions::outliers: left out of the points decomposed, label 0 through
 * labelInput()), subsamples large clouds, estimates or orients the normals of the decomposed points and carries them to every
 * point, and turns a single view's normals toward its sensor. Progress and notes go to PCL's
 * console (print_info, print_warn); their flags are those of pcl_astar_decomp, whose fields
 * here have the same names. The normals of \a in.points are changed in place where a rule
 * flips or turns them (no copy of a large cloud is made): pass a copy to keep them.
 * \throws InputError for an input it cannot prepare (no normals with NormalRule::Keep, Flip or
 * Orient; inward normals with Keep; points at one position; a planar cloud to estimate in 2D;
 * a subsample of fewer than 10 points; no normal estimated)
 * \throws std::invalid_argument for options out of range (InputOptions::validate) */
PCL_ASTAR_EXPORTS PreparedInput
prepareInput(const InputCloud& in, const InputOptions& options);

/** \brief A label for every point of \a p.cloud from \a astar, the decomposition of \a p.work:
 * its own labels when work is cloud; carried through PreparedInput::work_index when work is
 * cloud without its outliers; else (a subsample) StarDecomposition::labelCloud, during which
 * the outliers' normals are set to zero (no label, and no guard added for them) and then put
 * back. The outliers get label 0.
 * \param report optional, for a subsample: what labelCloud did; its \a invalid does not count
 * the outliers
 * \param progress optional, for a subsample: labelCloud's
 * \return false, with a PCL_ERROR, when labelCloud refuses */
PCL_ASTAR_EXPORTS bool
labelInput(const PreparedInput& p,
           const pcl::StarDecomposition<pcl::PointNormal>& astar,
           std::vector<std::uint32_t>& labels,
           pcl::StarDecomposition<pcl::PointNormal>::LabelReport* report = nullptr,
           const std::function<void(std::size_t, std::size_t)>& progress = {});

} // namespace pcl_astar
