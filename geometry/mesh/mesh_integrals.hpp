// Depth statistics integrated over a triangle mesh of the outer surface, two ways: flat triangles
// with one centroid point each (the naive method), or each triangle mapped exactly onto its
// subsphere (edges on crease arcs follow the arc through a smooth polynomial blend, then radial
// projection onto the sphere) and integrated with Radon's 7-point degree-5 rule. Depths /R;
// particle frame.
// Thread-safety: pure functions.
#pragma once

#include <vector>

#include "geometry/mesh/surface_mesh.hpp"

namespace qsphere {

enum class MeshQuadrature { FlatCentroid, CurvedDegree5 };

struct MeshIntegrals {
  double solid_angle = 0, area = 0;  ///< sr, and /R²
  double z_mean_solid_angle = 0, z_mean_surface = 0;
  std::vector<double> p_solid_angle;  ///< mass of each band of `edges` under dΩ (quadrature points
                                      ///< binned by depth: an approximation, not exact bands)
};

/// Integrates over `m`. CurvedDegree5 needs a mesh from mesh_outer_surface (triangles tagged with
/// their subsphere); FlatCentroid works on any closed mesh around O. `edges`: depth bins /R.
MeshIntegrals integrate_mesh(const TriangleMesh& m, const Particle& p, MeshQuadrature q,
                             const std::vector<double>& edges = {});

}  // namespace qsphere
