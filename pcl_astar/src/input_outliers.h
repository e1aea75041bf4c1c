/*
 * SPDX-License-Identifier: BSD-3-Clause
 *
 * prepareInput's outlier steps (private to the library): the search on the input, the points
 * decomposed without the outliers, and their normals carried back to every point.
 */
#pragma once

#include <pcl_astar/prepare_input.h>

#include <pcl/PointIndices.h>

namespace pcl_astar {
namespace detail {

/** InputOptions::outliers: findOutliers on the finite positions of p.cloud, in p.dim; fills
 * p.outliers and p.outlier_report, and says how many were found. */
void
findInputOutliers(const InputOptions& o, PreparedInput& p);

/** The indices of p.cloud that are not outliers, for the subsample. */
pcl::IndicesPtr
inlierIndices(const PreparedInput& p);

/** No subsample, some outliers: work becomes a copy of the other points of cloud, and
 * p.work_index says where each came from. */
void
keepInliers(PreparedInput& p);

/** After the normals of work were estimated or oriented, with work the points of cloud
 * without its outliers: their normals (and curvature) copied back to cloud. */
void
carryToCloud(PreparedInput& p);

/** Estimated normals: the outliers of cloud have none (zero). */
void
clearOutlierNormals(PreparedInput& p);

} // namespace detail
} // namespace pcl_astar
