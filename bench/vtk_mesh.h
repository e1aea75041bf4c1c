/*
 * SPDX-License-Identifier: BSD-3-Clause
 *
 * The shared meshes as VTK sees them, for the benches that test against the exact surface:
 * the polygons, their bounding box, and a vtkOBBTree with a tolerance relative to the model.
 */
#pragma once

#include <vtkCellArray.h>
#include <vtkNew.h>
#include <vtkOBBTree.h>
#include <vtkPoints.h>
#include <vtkPolyData.h>
#include <vtkSmartPointer.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <vector>

namespace pcl_astar {
namespace bench {

/** The axis-aligned box of a mesh's vertices and its diagonal. */
struct Bounds {
  double lo[3] = {INFINITY, INFINITY, INFINITY}, hi[3] = {-INFINITY, -INFINITY, -INFINITY};
  double diag = 0.0;
};

inline Bounds
boundsOf(const std::vector<std::array<double, 3>>& v)
{
  Bounds b;
  for (const auto& p : v)
    for (int j = 0; j < 3; ++j) {
      b.lo[j] = std::min(b.lo[j], p[j]);
      b.hi[j] = std::max(b.hi[j], p[j]);
    }
  b.diag = std::sqrt((b.hi[0] - b.lo[0]) * (b.hi[0] - b.lo[0]) + (b.hi[1] - b.lo[1]) * (b.hi[1] - b.lo[1]) +
                     (b.hi[2] - b.lo[2]) * (b.hi[2] - b.lo[2]));
  return b;
}

/** The mesh as VTK polygons (faces of fewer than three vertices left out). */
inline vtkSmartPointer<vtkPolyData>
polyData(const std::vector<std::array<double, 3>>& v, const std::vector<std::vector<long>>& faces)
{
  vtkNew<vtkPoints> points;
  for (const auto& p : v)
    points->InsertNextPoint(p[0], p[1], p[2]);
  vtkNew<vtkCellArray> cells;
  for (const auto& f : faces) {
    if (f.size() < 3)
      continue;
    cells->InsertNextCell(static_cast<vtkIdType>(f.size()));
    for (long id : f)
      cells->InsertCellPoint(static_cast<vtkIdType>(id));
  }
  auto mesh = vtkSmartPointer<vtkPolyData>::New();
  mesh->SetPoints(points);
  mesh->SetPolys(cells);
  return mesh;
}

/** An oriented-box tree on \a mesh, its tolerance 1e-7 of the model's diagonal \a diag (VTK's
 * default, 0.001, is absolute). */
inline vtkSmartPointer<vtkOBBTree>
obbTree(vtkPolyData* mesh, double diag)
{
  auto tree = vtkSmartPointer<vtkOBBTree>::New();
  tree->SetDataSet(mesh);
  tree->SetTolerance(1e-7 * diag);
  tree->BuildLocator();
  return tree;
}

} // namespace bench
} // namespace pcl_astar
