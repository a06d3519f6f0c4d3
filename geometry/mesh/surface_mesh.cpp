// Crease-conforming meshing of the outer surface. Arcs are subdivided once (shared by both
// patches), each patch gets a Fibonacci lattice of interior points on its subsphere, and CGAL's
// constrained Delaunay triangulation in a stereographic chart joins them (stereographic maps
// circles to circles, so the chart's Delaunay property is the sphere's). Particle frame and unit.
// Thread-safety: pure functions.
#include <CGAL/Constrained_Delaunay_triangulation_2.h>
#include <CGAL/Constrained_triangulation_face_base_2.h>
#include <CGAL/Exact_predicates_inexact_constructions_kernel.h>
#include <CGAL/Triangulation_face_base_with_info_2.h>
#include <CGAL/Triangulation_vertex_base_with_info_2.h>

#include <Eigen/Geometry>
#include <algorithm>
#include <cctype>
#include <cmath>
#include <filesystem>
#include <list>
#include <numbers>
#include <stdexcept>
#include <unordered_map>

#include "geometry/base/error.hpp"
#include "geometry/union/outer_surface.hpp"
#include "geometry/model/grid_hash.hpp"
#include "geometry/model/sphere_grid.hpp"
#include "geometry/mesh/sphere_hull.hpp"
#include "geometry/arrangement/sphere_neighbours.hpp"
#include "geometry/mesh/surface_mesh.hpp"

namespace qsphere {

namespace {

using K = CGAL::Exact_predicates_inexact_constructions_kernel;
struct VertexId {
  int id = -1;
};
struct FaceInfo {
  int nesting = -1;
};
using Vb = CGAL::Triangulation_vertex_base_with_info_2<VertexId, K>;
using Fbb = CGAL::Triangulation_face_base_with_info_2<FaceInfo, K>;
using Fb = CGAL::Constrained_triangulation_face_base_2<K, Fbb>;
using Tds = CGAL::Triangulation_data_structure_2<Vb, Fb>;
using Cdt = CGAL::Constrained_Delaunay_triangulation_2<K, Tds, CGAL::Exact_predicates_tag>;

// Nesting depth from the infinite face across constraints: odd depth = inside the patch.
void mark_domains(Cdt& cdt) {
  for (auto f : cdt.all_face_handles()) f->info().nesting = -1;
  std::list<Cdt::Edge> border;
  auto flood = [&](Cdt::Face_handle start, int level) {
    if (start->info().nesting != -1) return;
    std::list<Cdt::Face_handle> queue{start};
    while (!queue.empty()) {
      auto fh = queue.front();
      queue.pop_front();
      if (fh->info().nesting != -1) continue;
      fh->info().nesting = level;
      for (int i = 0; i < 3; ++i) {
        auto nb = fh->neighbor(i);
        if (nb->info().nesting != -1) continue;
        if (cdt.is_constrained(Cdt::Edge(fh, i))) border.emplace_back(fh, i);
        else queue.push_back(nb);
      }
    }
  };
  flood(cdt.infinite_face(), 0);
  while (!border.empty()) {
    const Cdt::Edge e = border.front();
    border.pop_front();
    auto nb = e.first->neighbor(e.second);
    if (nb->info().nesting == -1) flood(nb, e.first->info().nesting + 1);
  }
}

// Target edge length on a sphere of radius r for chord error eps: a triangle of circumradius ρc
// deviates ρc²/(2r) from its sphere; Delaunay triangles of a lattice of spacing h have ρc ≲ 0.8h,
// so h = 1.2√(rε) keeps the deviation below ~0.46ε (measured by check_mesh).
double edge_length(double r, double eps) { return std::min(1.2 * std::sqrt(r * eps), 0.5 * r); }

// Points closer than `radius` to any inserted point (the uniform grid hash).
class PointHash {
 public:
  explicit PointHash(double cell) : grid_(cell) {}
  void insert(const Eigen::Vector3d& p) { grid_.insert(p, p); }
  bool near(const Eigen::Vector3d& p, double radius) const {
    return grid_.any_near(p, [&](const Eigen::Vector3d& q) { return (q - p).squaredNorm() < radius * radius; });
  }

 private:
  GridHash<Eigen::Vector3d> grid_;
};

// Rotation taking +z to `pole`.
Eigen::Matrix3d frame_to(const Eigen::Vector3d& pole) {
  const Eigen::Vector3d b1 = pole.unitOrthogonal(), b2 = pole.cross(b1);
  Eigen::Matrix3d m;
  m.col(0) = b1;
  m.col(1) = b2;
  m.col(2) = pole;
  return m;
}

class Mesher {
 public:
  Mesher(const OuterSurface& s, double eps) : s_(s), eps_(eps) {}

  TriangleMesh run() {
    for (const auto& v : s_.vertices) add_vertex(v.p, MeshVertexKind::Corner, v.spheres);
    subdivide_arcs();
    for (std::uint32_t k = 0; k < s_.particle.spheres.size(); ++k) {
      if (s_.patches[k].state == PatchState::Bounded) mesh_patch(k);
      else if (s_.patches[k].state == PatchState::Whole) mesh_whole(k);
    }
    return std::move(m_);
  }

 private:
  int add_vertex(const Eigen::Vector3d& p, MeshVertexKind kind, std::array<std::uint32_t, 3> sp) {
    m_.vertices.push_back(p);
    m_.kind.push_back(kind);
    m_.spheres.push_back(sp);
    return int(m_.vertices.size()) - 1;
  }

  void subdivide_arcs() {
    const auto& sp = s_.particle.spheres;
    chains_.resize(s_.arcs.size());
    for (std::size_t a = 0; a < s_.arcs.size(); ++a) {
      const PatchArc& arc = s_.arcs[a];
      double r = sp[arc.left].radius;
      if (arc.right != kNoSphere) r = std::min(r, sp[arc.right].radius);
      const double h = edge_length(r, eps_);
      const bool whole = arc.v0 < 0;
      const int nseg = std::max(whole ? 3 : 1, int(std::ceil(arc.circle.radius * (arc.t1 - arc.t0) / h)));
      auto& chain = chains_[a];
      chain.push_back(whole ? -1 : arc.v0);
      for (int i = 1; i < nseg; ++i) {
        const double t = arc.t0 + (arc.t1 - arc.t0) * i / nseg;
        chain.push_back(add_vertex(arc.circle.at(t), MeshVertexKind::Crease, {arc.left, arc.right, kNoSphere}));
      }
      if (whole) {
        chain.front() = add_vertex(arc.circle.at(arc.t0), MeshVertexKind::Crease, {arc.left, arc.right, kNoSphere});
        chain.push_back(chain.front());
      } else {
        chain.push_back(arc.v1);
      }
      const int circle = int(m_.circles.size());
      m_.circles.push_back(arc.circle);
      for (int i = 0; i < nseg; ++i)
        m_.curved_edges.push_back({chain[i], chain[i + 1], circle, arc.t0 + (arc.t1 - arc.t0) * i / nseg,
                                   arc.t0 + (arc.t1 - arc.t0) * (i + 1) / nseg});
    }
  }

  void add_triangle(int a, int b, int c, std::uint32_t k) {
    const auto& S = s_.particle.spheres[k];
    const Eigen::Vector3d &pa = m_.vertices[a], &pb = m_.vertices[b], &pc = m_.vertices[c];
    const Eigen::Vector3d nrm = (pb - pa).cross(pc - pa);
    if (nrm.dot((pa + pb + pc) / 3.0 - S.centre) < 0) std::swap(b, c);
    m_.triangles.push_back({a, b, c});
    m_.triangle_sphere.push_back(k);
  }

  void mesh_whole(std::uint32_t k) {
    const Sphere& S = s_.particle.spheres[k];
    const double h = edge_length(S.radius, eps_);
    const std::size_t M = std::max<std::size_t>(12, std::size_t(std::ceil(4 * std::numbers::pi / (0.866 * (h / S.radius) * (h / S.radius)))));
    const SphereGrid g = triangulate_sphere_nodes(fibonacci_nodes(M));
    const int base = int(m_.vertices.size());
    for (const auto& n : g.nodes) add_vertex(S.centre + S.radius * n, MeshVertexKind::Interior, {k, kNoSphere, kNoSphere});
    for (const auto& t : g.triangles) add_triangle(base + t[0], base + t[1], base + t[2], k);
  }

  void mesh_patch(std::uint32_t k) {
    const Sphere& S = s_.particle.spheres[k];
    const double h = edge_length(S.radius, eps_);
    // Boundary vertices and constraint segments of this patch.
    std::vector<int> boundary;
    std::vector<std::pair<int, int>> segments;
    for (std::uint32_t a : s_.patches[k].arcs) {
      const auto& chain = chains_[a];
      for (std::size_t i = 0; i + 1 < chain.size(); ++i) segments.emplace_back(chain[i], chain[i + 1]);
      boundary.insert(boundary.end(), chain.begin(), chain.end());
    }
    std::sort(boundary.begin(), boundary.end());
    boundary.erase(std::unique(boundary.begin(), boundary.end()), boundary.end());
    // The patch's own pole (X̂_k on the outer surface; on the union's, one clear of its circles).
    const Eigen::Vector3d pole = s_.patches[k].pole;
    // Interior lattice: Fibonacci nodes of spacing ~h around the pole, only as far as the patch
    // reaches, kept where on the patch and ≥ 0.7h from every boundary vertex.
    double cos_max = 1.0;
    PointHash near(0.7 * h);
    for (int v : boundary) {
      const Eigen::Vector3d n = (m_.vertices[v] - S.centre) / S.radius;
      cos_max = std::min(cos_max, n.dot(pole));
      near.insert(m_.vertices[v]);
    }
    if (on_patch(s_, k, S.centre - S.radius * pole)) cos_max = -1.0;
    const std::size_t M = std::max<std::size_t>(12, std::size_t(std::ceil(4 * std::numbers::pi / (0.866 * (h / S.radius) * (h / S.radius)))));
    const Eigen::Matrix3d rot = frame_to(pole);
    std::vector<int> interior;
    for (std::size_t i = 0; i < M; ++i) {
      const Eigen::Vector3d node = fibonacci_node(i, M);
      if (node.z() < cos_max - 2.0 / double(M)) break;  // nodes are ordered by descending z
      const Eigen::Vector3d p = S.centre + S.radius * (rot * node);
      if (!on_patch(s_, k, p) || near.near(p, 0.7 * h)) continue;
      interior.push_back(add_vertex(p, MeshVertexKind::Interior, {k, kNoSphere, kNoSphere}));
    }
    // Chart: stereographic projection from the unit direction s farthest outside the patch
    // among the centres of the excluded caps (towards each neighbour, and −pole).
    std::vector<Eigen::Vector3d> cand{-pole};
    for (std::uint32_t l : s_.neighbours[k]) cand.push_back((s_.particle.spheres[l].centre - S.centre).normalized());
    Eigen::Vector3d best = cand[0];
    double best_gap = -1;
    for (const auto& c : cand) {
      if (on_patch(s_, k, S.centre + S.radius * c)) continue;
      double gap = 4.0;
      for (int v : boundary) gap = std::min(gap, ((m_.vertices[v] - S.centre) / S.radius - c).squaredNorm());
      if (gap > best_gap) {
        best_gap = gap;
        best = c;
      }
    }
    if (best_gap < 0) throw std::runtime_error("mesh: no projection centre outside patch " + std::to_string(k));
    const Eigen::Vector3d u1 = best.unitOrthogonal(), u2 = best.cross(u1);
    auto chart = [&](int v) {
      const Eigen::Vector3d n = (m_.vertices[v] - S.centre) / S.radius;
      const double den = 1.0 - n.dot(best);
      return K::Point_2(n.dot(u1) / den, n.dot(u2) / den);
    };
    Cdt cdt;
    std::unordered_map<int, Cdt::Vertex_handle> handle;
    auto insert = [&](int v) {
      auto vh = cdt.insert(chart(v));
      if (vh->info().id != -1 && vh->info().id != v)
        throw std::runtime_error("mesh: two vertices of patch " + std::to_string(k) + " coincide in the chart");
      vh->info().id = v;
      handle[v] = vh;
    };
    for (int v : boundary) insert(v);
    for (int v : interior) insert(v);
    for (const auto& [a0, b0] : segments) cdt.insert_constraint(handle.at(a0), handle.at(b0));
    if (cdt.number_of_vertices() != boundary.size() + interior.size())
      throw std::runtime_error("mesh: boundary arcs of patch " + std::to_string(k) + " cross in the chart");
    mark_domains(cdt);
    for (auto f : cdt.finite_face_handles())
      if (f->info().nesting % 2 == 1)
        add_triangle(f->vertex(0)->info().id, f->vertex(1)->info().id, f->vertex(2)->info().id, k);
  }

  const OuterSurface& s_;
  double eps_;
  TriangleMesh m_;
  std::vector<std::vector<int>> chains_;
};

// From units of R (the mesher works on the normalised particle) to the particle's unit.
void scale_mesh(TriangleMesh& m, double R) {
  if (R == 1.0) return;
  for (auto& v : m.vertices) v *= R;
  for (auto& c : m.circles) {
    c.centre *= R;
    c.radius *= R;
  }
}

}  // namespace

TriangleMesh mesh_outer_surface(const ParticleGeometry& g, const MeshOptions& o) {
  require(o.tolerance > 0 && o.tolerance < 0.1, "MeshOptions", "tolerance", "must be in (0, 0.1) R");
  require_overlap_bound(g.particle().spheres, g.source());  // check_mesh casts a ray per vertex
  if (!g.radial_graph().radial_graph) throw GeometryError(g.source(), "cannot mesh: " + g.radial_graph().summary());
  // Meshed in units of R, then scaled: the arrangement is built once, for the normalised particle.
  TriangleMesh m = Mesher(g.surface(), o.tolerance).run();
  scale_mesh(m, g.enveloping_radius());
  return m;
}

TriangleMesh mesh_outer_surface(const Particle& p, const MeshOptions& o) { return mesh_outer_surface(ParticleGeometry(p), o); }

TriangleMesh mesh_union(const Particle& p, const MeshOptions& o) {
  require(o.tolerance > 0 && o.tolerance < 0.1, "MeshOptions", "tolerance", "must be in (0, 0.1) R");
  require_overlap_bound(p.spheres, "particle");  // check_union_mesh tests each vertex against the balls near it
  TriangleMesh m = Mesher(union_surface(normalised(p)), o.tolerance).run();
  // Shells: triangles joined across shared edges. The triangles face away from their ball's
  // centre, out of the union, so a shell's signed volume is positive for a piece's outer
  // boundary and negative for a cavity's wall.
  std::vector<std::uint32_t> parent(m.triangles.size());
  for (std::uint32_t t = 0; t < parent.size(); ++t) parent[t] = t;
  auto root = [&](std::uint32_t x) {
    while (parent[x] != x) x = parent[x] = parent[parent[x]];
    return x;
  };
  std::unordered_map<long long, std::uint32_t> edge_owner;
  edge_owner.reserve(3 * m.triangles.size());
  for (std::uint32_t t = 0; t < m.triangles.size(); ++t)
    for (int e = 0; e < 3; ++e) {
      const int a = m.triangles[t][e], b = m.triangles[t][(e + 1) % 3];
      const long long key = (static_cast<long long>(std::min(a, b)) << 32) | static_cast<long long>(std::max(a, b));
      auto [it, fresh] = edge_owner.emplace(key, t);
      if (!fresh) parent[root(t)] = root(it->second);
    }
  std::vector<std::uint32_t> id(m.triangles.size(), kNoPatch);
  std::vector<double> signed_volume;
  m.triangle_shell.resize(m.triangles.size());
  for (std::uint32_t t = 0; t < m.triangles.size(); ++t) {
    const std::uint32_t r = root(t);
    if (id[r] == kNoPatch) {
      id[r] = std::uint32_t(signed_volume.size());
      signed_volume.push_back(0.0);
    }
    m.triangle_shell[t] = id[r];
    const auto& tr = m.triangles[t];
    signed_volume[id[r]] += m.vertices[tr[0]].dot(m.vertices[tr[1]].cross(m.vertices[tr[2]])) / 6.0;
  }
  for (double v : signed_volume) m.shell_cavity.push_back(v < 0);
  scale_mesh(m, p.enveloping_radius);
  return m;
}

TriangleMesh radial_icosphere_mesh(const Particle& p, int level) {
  const SphereGrid g = icosphere(level);
  std::vector<double> rho(g.nodes.size());
  RayCaster(p).cast(g.nodes, rho);
  TriangleMesh m;
  for (std::size_t i = 0; i < g.nodes.size(); ++i) {
    if (std::isnan(rho[i])) throw GeometryError("particle", "the particle has holes: it cannot be meshed radially");
    m.vertices.push_back(rho[i] * g.nodes[i]);
    m.kind.push_back(MeshVertexKind::Interior);
    m.spheres.push_back({kNoSphere, kNoSphere, kNoSphere});
  }
  m.triangles = g.triangles;
  m.triangle_sphere.assign(g.triangles.size(), kNoSphere);
  return m;
}

std::vector<std::array<int, 2>> crease_edges(const TriangleMesh& m) {
  // Each undirected edge with the subsphere of the first triangle seen on it; a second triangle
  // on another subsphere makes it a crease edge.
  std::unordered_map<std::uint64_t, std::uint32_t> first_sphere;
  first_sphere.reserve(3 * m.triangles.size());
  std::vector<std::array<int, 2>> out;
  for (std::size_t t = 0; t < m.triangles.size(); ++t)
    for (int k = 0; k < 3; ++k) {
      int a = m.triangles[t][k], b = m.triangles[t][(k + 1) % 3];
      if (a > b) std::swap(a, b);
      const std::uint64_t key = (std::uint64_t(std::uint32_t(a)) << 32) | std::uint32_t(b);
      const auto [it, fresh] = first_sphere.emplace(key, m.triangle_sphere[t]);
      if (!fresh && it->second != m.triangle_sphere[t]) out.push_back({a, b});
    }
  std::sort(out.begin(), out.end());
  out.erase(std::unique(out.begin(), out.end()), out.end());  // an edge of three or more triangles
  return out;
}

}  // namespace qsphere
