// |U ∩ M| for a union of balls and a mesh solid: ∂U's faces cut to the parts inside M, closed by
// the circles where the spheres cross M's triangles, integrated on the spheres; ∂M's triangles
// inside U integrated in their planes. The caller's unit and frame. Thread-safety: pure functions.
#include "geometry/shape/union_solid_overlap.hpp"

#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>
#include <limits>
#include <numbers>
#include <vector>

#include "geometry/arrangement/circle_constraints.hpp"
#include "geometry/arrangement/patch_integral.hpp"
#include "geometry/shape/triangle_union_area.hpp"
#include "geometry/statistics/smooth_integrand.hpp"
#include "geometry/union/outer_surface.hpp"
#include "geometry/union/union_faces.hpp"

namespace qsphere {

using smooth_terms::kVolume;
using smooth_terms::SmoothIntegrand;

namespace {

// Whether x (on the plane of triangle a, b, c, unit normal nu) lies in the closed triangle.
bool in_triangle(const Eigen::Vector3d& x, const Eigen::Vector3d& a, const Eigen::Vector3d& b, const Eigen::Vector3d& c,
                 const Eigen::Vector3d& nu) {
  return nu.dot((b - a).cross(x - a)) >= 0 && nu.dot((c - b).cross(x - b)) >= 0 && nu.dot((a - c).cross(x - c)) >= 0;
}

// The integration pole of a patch whose arcs are `arcs`: the direction among a fixed set (the
// builder's own, the 26 lattice directions and 8 off-lattice ones) whose pole and antipole lie
// farthest from every arc's circle (angular distance on the carrier), so that no arc passes
// through either: meshes and clumps built on axes put arcs through the builder's ±z otherwise.
Eigen::Vector3d robust_pole(const Patch& P, const std::vector<PatchArc>& all, const std::vector<std::uint32_t>& arcs) {
  std::vector<Eigen::Vector3d> cand{P.pole};
  for (int i = -1; i <= 1; ++i)
    for (int j = -1; j <= 1; ++j)
      for (int k = -1; k <= 1; ++k)
        if (i || j || k) cand.push_back(Eigen::Vector3d(i, j, k).normalized());
  const double g = (1 + std::sqrt(5.0)) / 2;
  for (int sx : {-1, 1})
    for (int sy : {-1, 1})
      for (int sz : {-1, 1}) cand.push_back(Eigen::Vector3d(sx * 1.0, sy * g, sz * g * g).normalized());
  Eigen::Vector3d best = P.pole;
  double best_score = -1;
  for (const Eigen::Vector3d& d : cand) {
    double score = INFINITY;
    for (std::uint32_t ai : arcs) {
      const Circle3& C = all[ai].circle;
      const Eigen::Vector3d w = C.centre - P.centre;
      const double along = w.dot(C.axis);
      const double alpha = std::atan2(C.radius, along);  // angular radius about the axis C.axis
      for (const double c : {d.dot(C.axis), -d.dot(C.axis)})
        score = std::min(score, std::abs(std::acos(std::clamp(c, -1.0, 1.0)) - alpha));
    }
    if (score > best_score + 1e-12) best_score = score, best = d;
  }
  return best;
}

}  // namespace

UnionSolidOverlap union_solid_overlap(std::span<const Sphere> balls, const SolidMesh& m, double tol) {
  UnionSolidOverlap out;
  out.solid_volume = solid_mass_properties(m).volume;
  if (balls.empty()) {
    out.solid_only = out.symmetric_difference = out.solid_volume;
    return out;
  }
  // The union builders work in a unit ball: centre on the balls' box, scale by their reach.
  Eigen::Vector3d lo = Eigen::Vector3d::Constant(INFINITY), hi = -lo;
  for (const Sphere& s : balls) {
    lo = lo.cwiseMin(s.centre - Eigen::Vector3d::Constant(s.radius));
    hi = hi.cwiseMax(s.centre + Eigen::Vector3d::Constant(s.radius));
  }
  const Eigen::Vector3d mid = 0.5 * (lo + hi);
  double L = 0;
  for (const Sphere& s : balls) L = std::max(L, (s.centre - mid).norm() + s.radius);
  Particle q;
  q.enveloping_radius = 1;
  for (const Sphere& s : balls) q.spheres.push_back({(s.centre - mid) / L, s.radius / L});
  SolidMesh mm = m;
  for (auto& v : mm.vertices) v = (v - mid) / L;
  const double L3 = L * L * L;

  const OuterSurface surface = union_surface(q);
  const UnionFaces u = union_faces(surface);
  const auto& sp = surface.particle.spheres;  // as the builder kept them (near-duplicates merged)
  SmoothIntegrand mass;
  mass.mass_only = true;
  const patch::PatchSums whole = patch::integrate_patches(u.faces, mass, tol / (2 * L3));
  out.union_volume = whole.sum[kVolume] * L3;

  // The cut arrangement: the faces of ∂U, each reduced to its part inside M.
  PatchArrangement A;
  A.patches = u.faces.patches;
  for (Patch& P : A.patches) P.arcs.clear();
  std::vector<double> cuts;
  struct Tri {
    Eigen::Vector3d a, b, c, nu, lo, hi;
  };
  std::vector<Tri> tris;
  for (const auto& t : mm.triangles) {
    Tri r{mm.vertices[t[0]], mm.vertices[t[1]], mm.vertices[t[2]], {}, {}, {}};
    r.nu = (r.b - r.a).cross(r.c - r.a).normalized();
    r.lo = r.a.cwiseMin(r.b).cwiseMin(r.c);
    r.hi = r.a.cwiseMax(r.b).cwiseMax(r.c);
    tris.push_back(r);
  }
  // ∂U's crease arcs, cut where they cross a triangle; the pieces inside M kept.
  for (const PatchArc& arc : u.faces.arcs) {
    const Circle3& C = arc.circle;
    cuts.assign({arc.t0, arc.t1});
    for (const Tri& T : tris) {
      // The circle's box against the triangle's: no crossing without overlap.
      const Eigen::Vector3d reach = C.radius * (Eigen::Vector3d::Ones() - C.axis.cwiseAbs2()).cwiseMax(0.0).cwiseSqrt();
      if (((C.centre + reach).array() < T.lo.array()).any() || ((C.centre - reach).array() > T.hi.array()).any()) continue;
      const std::size_t before = cuts.size();
      arcs::trig_crossings(C.radius * T.nu.dot(C.e1), C.radius * T.nu.dot(C.e2), -T.nu.dot(C.centre - T.a), arc.t0, arc.t1, cuts);
      for (std::size_t i = before; i < cuts.size();)
        if (in_triangle(C.at(cuts[i]), T.a, T.b, T.c, T.nu)) ++i;
        else cuts.erase(cuts.begin() + std::ptrdiff_t(i));
    }
    std::sort(cuts.begin(), cuts.end());
    for (std::size_t i = 0; i + 1 < cuts.size(); ++i) {
      if (!(cuts[i + 1] > cuts[i])) continue;
      if (!inside_solid(mm, C.at(0.5 * (cuts[i] + cuts[i + 1])))) continue;
      PatchArc piece = arc;
      piece.t0 = cuts[i];
      piece.t1 = cuts[i + 1];
      piece.v0 = piece.v1 = -1;
      const auto idx = std::uint32_t(A.arcs.size());
      A.arcs.push_back(piece);
      if (piece.left != kNoPatch) A.patches[piece.left].arcs.push_back(idx);
      if (piece.right != kNoPatch) A.patches[piece.right].arcs.push_back(idx);
    }
  }
  // The circles where each sphere crosses a triangle, inside the triangle and outside the other
  // balls, M on their left (axis −ν: the side towards the solid's inside).
  std::vector<std::vector<std::uint32_t>> faces_of(sp.size());
  for (std::uint32_t f = 0; f < u.face_sphere.size(); ++f) faces_of[u.face_sphere[f]].push_back(f);
  std::vector<arcs::TrigConstraint> cons;
  for (std::uint32_t k = 0; k < sp.size(); ++k) {
    if (faces_of[k].empty()) continue;
    const Sphere& S = sp[k];
    for (const Tri& T : tris) {
      if (((S.centre.array() + S.radius) < T.lo.array()).any() || ((S.centre.array() - S.radius) > T.hi.array()).any()) continue;
      const double h = T.nu.dot(S.centre - T.a);
      const double rho2 = S.radius * S.radius - h * h;
      if (!(rho2 > 0)) continue;
      const Circle3 C = make_circle(S.centre - h * T.nu, -T.nu, std::sqrt(rho2));
      cons.clear();
      const Eigen::Vector3d P[3] = {T.a, T.b, T.c};
      for (int e = 0; e < 3; ++e) {
        const Eigen::Vector3d mvec = T.nu.cross(P[(e + 1) % 3] - P[e]);  // inward edge normal
        cons.push_back({C.radius * mvec.dot(C.e1), C.radius * mvec.dot(C.e2), -mvec.dot(C.centre - P[e]), -1 - e});
      }
      for (std::uint32_t j : surface.neighbours[k]) cons.push_back(arcs::outside_ball(C, sp[j], int(j)));
      for (const arcs::KeptArc& ka : arcs::kept_arcs(cons)) {
        PatchArc arc;
        arc.circle = C;
        arc.t0 = ka.t0;
        arc.t1 = ka.t1;
        arc.kind = ArcKind::Silhouette;
        arc.left = faces_of[k].front();
        if (faces_of[k].size() > 1) {
          const Eigen::Vector3d x = C.at(0.5 * (ka.t0 + ka.t1));
          for (std::uint32_t f : faces_of[k])
            if (on_face(surface, u, f, x)) arc.left = f;
        }
        const auto idx = std::uint32_t(A.arcs.size());
        A.arcs.push_back(arc);
        A.patches[arc.left].arcs.push_back(idx);
      }
    }
  }
  for (Patch& P : A.patches) {
    if (P.state == PatchState::Whole && !P.arcs.empty()) P.state = PatchState::Bounded;
    P.pole = robust_pole(P, A.arcs, P.arcs);
    P.wedge_from = P.wedge_to = 0;  // no arc passes through the new antipole
  }
  decide_antipoles(A, [&](std::uint32_t f, const Eigen::Vector3d& p) { return on_face(surface, u, f, p) && inside_solid(mm, p); });
  const patch::PatchSums curved = patch::integrate_patches(A, mass, tol / (2 * L3));
  // ∂M inside U: (1/3) ∫ x·ν dA = (1/3)(ν·a) |T ∩ U| on each triangle.
  double planar = 0, planar_err = 0;
  std::vector<Sphere> near;
  for (const Tri& T : tris) {
    near.clear();
    for (const Sphere& S : sp)
      if (!(((S.centre.array() + S.radius) < T.lo.array()).any() || ((S.centre.array() - S.radius) > T.hi.array()).any()))
        near.push_back(S);
    if (near.empty()) continue;
    const double area = triangle_area_inside_balls(T.a, T.b, T.c, near);
    planar += T.nu.dot(T.a) * area / 3;
    planar_err += 64 * std::numeric_limits<double>::epsilon() * std::abs(T.nu.dot(T.a)) * (T.hi - T.lo).squaredNorm();
  }
  out.common = (curved.sum[kVolume] + planar) * L3;
  out.union_only = out.union_volume - out.common;
  out.solid_only = out.solid_volume - out.common;
  out.symmetric_difference = out.union_only + out.solid_only;
  out.error = (whole.err[kVolume] + curved.err[kVolume] + planar_err) * L3 + solid_mass_properties(m).volume_error;
  return out;
}

}  // namespace qsphere
