// Triangulation of nodes on the unit sphere by their convex hull (CGAL inside the .cpp, the grid
// code's only CGAL use). Unit sphere, body frame. Thread-safety: pure function.
#pragma once

#include <Eigen/Core>
#include <vector>

#include "geometry/model/sphere_grid.hpp"

namespace qsphere {

/// Triangulation of nodes lying on the unit sphere: their convex hull (CGAL), which for points on
/// a sphere is the spherical Delaunay triangulation. Needs N ≥ 4 points not all coplanar.
SphereGrid triangulate_sphere_nodes(std::vector<Eigen::Vector3d> nodes);

}  // namespace qsphere
