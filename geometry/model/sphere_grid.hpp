// Grids of nodes on the unit sphere (the paper's "triangular grid" on the enveloping sphere):
// spherical Fibonacci lattice for any N, icosphere levels, and their triangulations.
// Unit vectors (multiply by R). Thread-safety: pure functions.
#pragma once

#include <Eigen/Core>
#include <array>
#include <cstddef>
#include <vector>

namespace qsphere {

/// Nodes and triangles (counter-clockwise seen from outside, so normals point outward).
struct SphereGrid {
  std::vector<Eigen::Vector3d> nodes;            ///< unit vectors, N of them
  std::vector<std::array<int, 3>> triangles;     ///< indices into nodes, 2N − 4 of them
};

/// Node i of the N-point spherical Fibonacci lattice: z = 1 − (2i+1)/N, azimuth 2π·frac(i/φ).
/// Equal-area in the sense that each point stands for 4π/N of solid angle.
Eigen::Vector3d fibonacci_node(std::size_t i, std::size_t n);

/// All N Fibonacci nodes (N ≥ 1).
std::vector<Eigen::Vector3d> fibonacci_nodes(std::size_t n);

/// Icosphere of subdivision `level` ≥ 0: 10·4^level + 2 nodes, 20·4^level triangles, nodes
/// projected to the unit sphere after each midpoint subdivision.
SphereGrid icosphere(int level);

/// The level whose icosphere has exactly n nodes, or −1 when n ≠ 10·4^L + 2.
int icosphere_level_for(std::size_t n);

}  // namespace qsphere
