// CGAL Surface_mesh checks of a TriangleMesh (closed, valid, outward, self-intersection, area,
// volume, distances to the surface). Particle frame and unit. Thread-safety: pure functions.
#include <CGAL/Exact_predicates_inexact_constructions_kernel.h>
#include <CGAL/Polygon_mesh_processing/measure.h>
#include <CGAL/Polygon_mesh_processing/orientation.h>
#include <CGAL/Polygon_mesh_processing/self_intersections.h>
#include <CGAL/Surface_mesh.h>
#include <CGAL/boost/graph/helpers.h>

#include <algorithm>
#include <cmath>
#include <sstream>
#include <type_traits>
#include <unordered_map>
#include <stdexcept>

#include "geometry/model/ball_grid.hpp"
#include "geometry/base/error.hpp"
#include "geometry/statistics/exact_statistics.hpp"
#include "geometry/model/particle_io.hpp"
#include "geometry/rays/radial_depth.hpp"
#include "geometry/mesh/cgal_mesh.hpp"
#include "geometry/mesh/mesh_check.hpp"
#include "geometry/mesh/triangle_measures.hpp"

namespace qsphere {

namespace {

using cgal_mesh::K;
using cgal_mesh::Mesh;
using cgal_mesh::to_surface_mesh;
namespace PMP = CGAL::Polygon_mesh_processing;

// The counts and CGAL's topological checks of both mesh kinds (orientation is checked by each).
MeshReport topology_checks(const TriangleMesh& m, Mesh& sm) {
  MeshReport r;
  r.vertices = m.vertices.size();
  r.triangles = m.triangles.size();
  for (auto k : m.kind) {
    r.crease_vertices += k != MeshVertexKind::Interior;
    r.corners += k == MeshVertexKind::Corner;
  }
  r.manifold = to_surface_mesh(m, sm) && CGAL::is_valid_polygon_mesh(sm);
  r.closed = r.manifold && CGAL::is_closed(sm);
  if (r.closed) {
    r.self_intersecting = PMP::does_self_intersect(sm);
    r.volume = PMP::volume(sm);
  }
  r.area = r.manifold ? PMP::area(sm) : 0.0;
  return r;
}

// The largest distance from a triangle to its subsphere's surface (inside the sphere).
double max_chord_error(const TriangleMesh& m, const std::vector<Sphere>& sp) {
  double e = 0;
  for (std::size_t t = 0; t < m.triangles.size(); ++t) {
    const std::uint32_t k = m.triangle_sphere[t];
    if (k == kNoSphere) continue;
    const auto& tr = m.triangles[t];
    e = std::max(e, sp[k].radius - point_triangle_distance(sp[k].centre, m.vertices[tr[0]], m.vertices[tr[1]], m.vertices[tr[2]]));
  }
  return e;
}

}  // namespace

bool triangles_self_intersect(const std::vector<Eigen::Vector3d>& vertices,
                              const std::vector<std::array<std::uint32_t, 3>>& triangles) {
  TriangleMesh m;
  m.vertices = vertices;
  m.triangles.reserve(triangles.size());
  for (const auto& t : triangles) m.triangles.push_back({int(t[0]), int(t[1]), int(t[2])});
  Mesh sm;
  if (!to_surface_mesh(m, sm)) return true;  // not a manifold: the caller checked it is
  return PMP::does_self_intersect(sm);
}

MeshReport check_mesh(const TriangleMesh& m, const Particle& p) { return check_mesh(m, ParticleGeometry(p)); }

MeshReport check_mesh(const TriangleMesh& m, const ParticleGeometry& g) {
  const Particle& p = g.particle();
  Mesh sm;
  MeshReport r = topology_checks(m, sm);
  if (r.closed) r.outward = PMP::is_outward_oriented(sm);

  const RayCaster& caster = g.caster();
  std::vector<Eigen::Vector3d> dirs(m.vertices.size());
  for (std::size_t i = 0; i < dirs.size(); ++i) dirs[i] = m.vertices[i].normalized();
  std::vector<double> rho(dirs.size());
  caster.cast(dirs, rho);
  for (std::size_t i = 0; i < dirs.size(); ++i) {
    const double e = std::isnan(rho[i]) ? INFINITY : std::abs(rho[i] - m.vertices[i].norm());
    r.max_vertex_error = std::max(r.max_vertex_error, e);
    if (m.kind[i] == MeshVertexKind::Interior) continue;
    for (std::uint32_t k : m.spheres[i]) {
      if (k == kNoSphere) continue;
      const Sphere& s = p.spheres[k];
      r.max_crease_error = std::max(r.max_crease_error, std::abs((m.vertices[i] - s.centre).norm() - s.radius));
    }
  }
  r.max_chord_error = max_chord_error(m, p.spheres);
  return r;
}

MeshReport check_union_mesh(const TriangleMesh& m, const Particle& p) {
  Mesh sm;
  MeshReport r = topology_checks(m, sm);
  // Each shell's signed volume (about the first vertex: the shells may lie far from O).
  const std::size_t shells = m.shell_cavity.size();
  std::vector<double> vol(shells, 0.0);
  const Eigen::Vector3d o = m.vertices.empty() ? Eigen::Vector3d::Zero() : m.vertices[0];
  for (std::size_t t = 0; t < m.triangles.size() && t < m.triangle_shell.size(); ++t) {
    const auto& tr = m.triangles[t];
    vol[m.triangle_shell[t]] +=
        (m.vertices[tr[0]] - o).dot((m.vertices[tr[1]] - o).cross(m.vertices[tr[2]] - o)) / 6.0;
  }
  const UnionProperties u = union_properties(p);
  std::size_t pieces = 0, cavities = 0;
  bool signs = m.triangle_shell.size() == m.triangles.size();
  for (std::size_t c = 0; c < shells; ++c) {
    (m.shell_cavity[c] ? cavities : pieces) += 1;
    signs = signs && (m.shell_cavity[c] ? vol[c] < 0 : vol[c] > 0);
  }
  r.outward = r.closed && signs && pieces == u.pieces && cavities == u.cavities;
  // Vertices: on their subsphere(s), and not inside any other ball (a grid of the balls).
  const auto& sp = p.spheres;
  const BallGrid grid(sp);
  for (std::size_t i = 0; i < m.vertices.size(); ++i) {
    const Eigen::Vector3d& v = m.vertices[i];
    double e = 0;
    for (std::uint32_t k : m.spheres[i])
      if (k != kNoSphere) e = std::max(e, std::abs((v - sp[k].centre).norm() - sp[k].radius));
    grid.for_each_near(v, [&](std::uint32_t l) {
      for (std::uint32_t k : m.spheres[i])
        if (k == l) return;
      e = std::max(e, sp[l].radius - (v - sp[l].centre).norm());
    });
    r.max_vertex_error = std::max(r.max_vertex_error, e);
    if (m.kind[i] != MeshVertexKind::Interior)
      for (std::uint32_t k : m.spheres[i])
        if (k != kNoSphere)
          r.max_crease_error = std::max(r.max_crease_error, std::abs((v - sp[k].centre).norm() - sp[k].radius));
  }
  r.max_chord_error = max_chord_error(m, sp);
  return r;
}

}  // namespace qsphere
