/*
 * SPDX-License-Identifier: BSD-3-Clause
 *
 * Exact visibility on a shared mesh, for the benches that score against the true surface:
 * "x truly sees p" when the segment from x to p (stopped 1e-6 of the diagonal short of p, which
 * lies on its own triangles) crosses no triangle (VTK's vtkOBBTree), and whether a point is
 * inside the mesh (vtkOBBTree::InsideOrOutside).
 */
#pragma once

#include "vtk_mesh.h"

#include <pcl/point_cloud.h>
#include <pcl/point_types.h>

#include <omp.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdint>
#include <vector>

namespace pcl_astar {
namespace bench {

/** Exact visibility of a cloud's points on a mesh. One tree per thread: VTK's locators keep
 * scratch state, so threads do not share one. The points are those of the cloud given last
 * (to the constructor or setPoints), which must outlive the queries. */
class ExactVisibility {
public:
  using Cloud = pcl::PointCloud<pcl::PointNormal>;

  ExactVisibility(const std::vector<std::array<double, 3>>& v, const std::vector<std::vector<long>>& faces,
                  const Cloud& cloud)
  : bounds(boundsOf(v)), cloud_(&cloud), mesh_(polyData(v, faces)), threads_(std::max(1, omp_get_max_threads()))
  {
    for (int t = 0; t < threads_; ++t)
      trees_.push_back(obbTree(mesh_, bounds.diag));
  }
  /** The points queried from now on. */
  void
  setPoints(const Cloud& cloud)
  {
    cloud_ = &cloud;
  }
  /** Exact visibility from \a x of the given points (all when \a which is null) into \a seen. */
  void
  see(const double* x, std::vector<std::uint8_t>& seen, const pcl::Indices* which = nullptr)
  {
    const Cloud& cloud = *cloud_;
    seen.assign(cloud.size(), 0);
    const long count = which ? static_cast<long>(which->size()) : static_cast<long>(cloud.size());
#pragma omp parallel num_threads(threads_)
    {
      vtkNew<vtkPoints> hits;
      vtkOBBTree* mine = trees_[static_cast<std::size_t>(omp_get_thread_num())];
#pragma omp for schedule(dynamic, 256)
      for (long k = 0; k < count; ++k) {
        const std::size_t i = which ? static_cast<std::size_t>((*which)[static_cast<std::size_t>(k)])
                                    : static_cast<std::size_t>(k);
        const double p[3] = {cloud[i].x, cloud[i].y, cloud[i].z};
        const double d[3] = {p[0] - x[0], p[1] - x[1], p[2] - x[2]};
        const double len = std::sqrt(d[0] * d[0] + d[1] * d[1] + d[2] * d[2]);
        if (len < 1e-9 * bounds.diag) {
          seen[i] = 1;
          continue;
        }
        const double stop = 1.0 - 1e-6 * bounds.diag / len;
        const double q[3] = {x[0] + stop * d[0], x[1] + stop * d[1], x[2] + stop * d[2]};
        seen[i] = mine->IntersectWithLine(x, q, hits, nullptr) == 0;
      }
    }
    tests += static_cast<std::size_t>(count);
  }
  /** Whether \a x is inside the mesh (vtkOBBTree::InsideOrOutside). */
  bool
  inside(const double* x) const
  {
    return trees_[0]->InsideOrOutside(x) == -1;
  }
  /** The first thread's tree. */
  vtkOBBTree*
  tree() const
  {
    return trees_[0];
  }
  /** Thread \a t's tree (t below threads()), for callers that cast their own segments. */
  vtkOBBTree*
  tree(int t) const
  {
    return trees_[static_cast<std::size_t>(t)];
  }
  /** The trees there are, one per thread. */
  int
  threads() const
  {
    return threads_;
  }

  const Bounds bounds;
  std::size_t tests = 0; ///< segments tested so far

private:
  const Cloud* cloud_;
  vtkSmartPointer<vtkPolyData> mesh_;
  int threads_;
  std::vector<vtkSmartPointer<vtkOBBTree>> trees_;
};

} // namespace bench
} // namespace pcl_astar
