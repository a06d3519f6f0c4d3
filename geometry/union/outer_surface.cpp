// Exact arrangement of the outer surface: crease and silhouette arcs decided once per circle with
// trigonometric side tests, vertices computed once per canonical key. Particle frame and unit.
// Thread-safety: pure functions.
#include "geometry/union/outer_surface.hpp"

#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>
#include <map>
#include <numbers>
#include <sstream>
#include <tuple>

#include "geometry/arrangement/circle_constraints.hpp"
#include "geometry/arrangement/sphere_neighbours.hpp"
#include "geometry/model/sphere_grid.hpp"

namespace qsphere {

namespace {

// Constraint ids of this builder: ≥ 0 outside subsphere id; −1, −2 front-facing on the first /
// second sphere of a crease.
using arcs::kept_arcs;
using arcs::KeptArc;
using arcs::kNoBreak;
using arcs::TrigConstraint;
using arcs::outside_ball;


// Inside ball s along the circle (the complement of outside_ball; boundary points count for both).
TrigConstraint inside_ball(const Circle3& c, const Sphere& s) {
  const TrigConstraint g = outside_ball(c, s, 0);
  return {-g.A, -g.B, -g.C, 0};
}

// Facing away from O on sphere X: (q − X)·q ≥ 0.
TrigConstraint front_facing(const Circle3& c, const Eigen::Vector3d& X, int id) {
  const Eigen::Vector3d m = c.centre;
  const Eigen::Vector3d g = 2 * m - X;
  return {c.radius * g.dot(c.e1), c.radius * g.dot(c.e2),
          -(m.squaredNorm() + c.radius * c.radius - X.dot(m)), id};
}

// +1: the facing constraint g holds all round the circle, −1: nowhere, 0: it changes sign. A
// sphere containing O (outside_o false) faces away from O everywhere.
int facing_everywhere(bool outside_o, const TrigConstraint& g) {
  if (!outside_o) return 1;
  const double R = std::hypot(g.A, g.B);
  return -g.C >= R ? 1 : (-g.C <= -R ? -1 : 0);
}

// The facing constraints of an overhang fold on the crease circle c of spheres a and b: there
// the circle faces away from O on one sphere and towards O on the other, and the union's
// boundary folds under itself. A sphere containing O (outside_o false) faces away everywhere:
// its "faces away" constraint holds trivially and is left out. One definition for the surface's
// count (folded_pieces) and the optimiser's early-exit test (crease_folds).
struct FoldFacing {
  bool outside_a, outside_b;  // O outside sphere a, b
  TrigConstraint a, b;        // kept where a (b) faces away from O along c
};

FoldFacing fold_facing(const Circle3& c, const Sphere& a, const Sphere& b) {
  return {a.centre.norm() > a.radius, b.centre.norm() > b.radius, front_facing(c, a.centre, -1),
          front_facing(c, b.centre, -2)};
}

// No fold anywhere: each sphere faces the same way all round the circle, and both the same way.
bool fold_impossible(const FoldFacing& f) {
  const int fa = facing_everywhere(f.outside_a, f.a);
  return fa != 0 && fa == facing_everywhere(f.outside_b, f.b);
}

// Appends the side's two facing constraints: a faces away from O and b towards it (a_away), or
// the converse. Only a side whose O-facing sphere has O outside can fold (the callers check
// outside_b for a_away, outside_a otherwise).
void push_fold_side(const FoldFacing& f, bool a_away, std::vector<TrigConstraint>& out) {
  auto flip = [](TrigConstraint g) { return TrigConstraint{-g.A, -g.B, -g.C, g.id}; };
  if (a_away) {
    if (f.outside_a) out.push_back(f.a);
    out.push_back(flip(f.b));
  } else {
    out.push_back(flip(f.a));
    if (f.outside_b) out.push_back(f.b);
  }
}

// Pieces of the crease circle c of spheres a and b that lie outside every other ball (`outside`,
// constraints already built for c) yet face O on exactly one of a, b: the overhang folds.
std::size_t folded_pieces(const Circle3& c, const Sphere& a, const Sphere& b,
                          const std::vector<TrigConstraint>& outside) {
  const FoldFacing ff = fold_facing(c, a, b);
  if (fold_impossible(ff)) return 0;
  std::size_t n = 0;
  for (bool a_away : {true, false}) {
    if (!(a_away ? ff.outside_b : ff.outside_a)) continue;
    std::vector<TrigConstraint> f = outside;
    push_fold_side(ff, a_away, f);
    n += kept_arcs(f).size();
  }
  return n;
}



class Builder {
 public:
  Builder(const Particle& p, bool union_boundary) {
    s_.particle = p;
    s_.union_boundary = union_boundary;
    const auto& sp = p.spheres;
    SphereAdjacency adjacency = sphere_adjacency(sp, "particle");
    buried_ = std::move(adjacency.buried);
    s_.neighbours = std::move(adjacency.neighbours);
    for (bool m : adjacency.merged) s_.merged_near_duplicates += m;
    s_.patches.resize(sp.size());
    for (std::size_t k = 0; k < sp.size(); ++k) {
      Patch& P = s_.patches[k];
      P.centre = sp[k].centre;
      P.radius = sp[k].radius;
      const double a = sp[k].centre.norm();
      P.pole = a > 0 ? Eigen::Vector3d(sp[k].centre / a) : Eigen::Vector3d::UnitZ();
    }
  }

  OuterSurface build() {
    const auto& sp = s_.particle.spheres;
    for (std::uint32_t k = 0; k < sp.size(); ++k) {
      if (buried_[k]) {
        s_.patches[k].state = PatchState::Buried;
        continue;
      }
      for (std::uint32_t j : s_.neighbours[k])
        if (j > k) crease(k, j);
      if (has_silhouette(k)) silhouette(k);
    }
    for (std::uint32_t a = 0; a < s_.arcs.size(); ++a) {
      s_.patches[s_.arcs[a].left].arcs.push_back(a);
      if (s_.arcs[a].right != kNoSphere) s_.patches[s_.arcs[a].right].arcs.push_back(a);
    }
    for (std::uint32_t k = 0; k < sp.size(); ++k) {
      if (buried_[k]) continue;
      if (!s_.patches[k].arcs.empty()) {
        s_.patches[k].state = PatchState::Bounded;
      } else {
        const Eigen::Vector3d dir =
            sp[k].centre.norm() > 0 ? Eigen::Vector3d(sp[k].centre.normalized()) : Eigen::Vector3d::UnitZ();
        s_.patches[k].state = on_patch(s_, k, sp[k].centre + sp[k].radius * dir) ? PatchState::Whole
                                                                                   : PatchState::Covered;
      }
    }
    if (s_.union_boundary) clear_poles();
    decide_antipoles(s_, [this](std::uint32_t k, const Eigen::Vector3d& p) { return on_patch(s_, k, p); });
    return std::move(s_);
  }

 private:
  // The union's whole boundary has no silhouettes: every exposed point of a sphere counts.
  bool has_silhouette(std::uint32_t k) const {
    return !s_.union_boundary && s_.particle.spheres[k].centre.norm() > s_.particle.spheres[k].radius;
  }

  // The union's patches face every way (a cavity's walls face O), so the radial pole X̂_k may pass
  // close to an arc, where the frame's azimuth turns fast and the adaptive line integrals
  // subdivide deeply (or lands on the boundary). Each bounded patch takes instead the direction,
  // of 64 spread ones, whose pole and antipole keep the greatest angle to every circle its arcs
  // lie on.
  void clear_poles() {
    static const std::vector<Eigen::Vector3d> candidates = [] {
      std::vector<Eigen::Vector3d> d;
      const int n = 64;
      for (int i = 0; i < n; ++i) {  // a spherical Fibonacci set, slightly off the axes
        const double z = 1 - (2 * i + 1.0) / n, r = std::sqrt(1 - z * z), phi = 2.399963229728653 * i + 0.1;
        d.emplace_back(r * std::cos(phi), r * std::sin(phi), z);
      }
      return d;
    }();
    for (Patch& P : s_.patches) {
      if (P.state != PatchState::Bounded) continue;
      double best = -1;
      for (const Eigen::Vector3d& d : candidates) {
        double clearance = std::numbers::pi;
        for (std::uint32_t a : P.arcs) {
          const Circle3& c = s_.arcs[a].circle;
          // The circle's angular radius about its axis, seen from the carrier's centre.
          const double h = (c.centre - P.centre).dot(c.axis);
          const double theta = std::acos(std::clamp(h / P.radius, -1.0, 1.0));
          const double angle = std::acos(std::clamp(d.dot(c.axis), -1.0, 1.0));
          clearance = std::min({clearance, std::abs(angle - theta), std::abs(std::numbers::pi - angle - theta)});
        }
        if (clearance > best) best = clearance, P.pole = d;
      }
    }
  }

  // Crease of k < j: axis from j towards k, so patch k lies on the left in +t.
  void crease(std::uint32_t k, std::uint32_t j) {
    const auto& sp = s_.particle.spheres;
    const auto circle = crease_circle(sp[k], sp[j]);
    if (!circle) return;
    const Circle3& c = *circle;
    std::vector<TrigConstraint> cons;
    // Hidden by the common neighbours: no arc, no fold (kept_arcs would keep nothing of either).
    if (!arcs::common_outside(c, sp, s_.neighbours[k], s_.neighbours[j], cons)) return;
    if (!s_.union_boundary) s_.overhang_crease_arcs += folded_pieces(c, sp[k], sp[j], cons);
    if (has_silhouette(k)) cons.push_back(front_facing(c, sp[k].centre, -1));
    if (has_silhouette(j)) cons.push_back(front_facing(c, sp[j].centre, -2));
    for (const KeptArc& ka : kept_arcs(cons))
      add_arc(c, ka, k, j, ArcKind::Crease, crease_vertex(k, j, ka.id0, c.at(ka.t0)),
              crease_vertex(k, j, ka.id1, c.at(ka.t1)));
  }

  void add_arc(const Circle3& c, const KeptArc& ka, std::uint32_t left, std::uint32_t right, ArcKind kind,
               int v0, int v1) {
    PatchArc arc;
    arc.circle = c;
    arc.t0 = ka.t0;
    arc.t1 = ka.t1;
    arc.left = left;
    arc.right = right;
    arc.kind = kind;
    arc.v0 = v0;
    arc.v1 = v1;
    s_.arcs.push_back(arc);
  }

  // Silhouette of k: the circle of tangency of rays from O, axis X̂_k (patch on the left).
  void silhouette(std::uint32_t k) {
    const auto& sp = s_.particle.spheres;
    const Circle3 c = *silhouette_circle(sp[k]);  // called only for spheres with a silhouette
    std::vector<TrigConstraint> cons;
    arcs::ArcClipper clip;
    for (std::uint32_t l : s_.neighbours[k]) {
      cons.push_back(outside_ball(c, sp[l], int(l)));
      clip.add(cons.back());
      if (clip.empty()) return;  // hidden whole: kept_arcs would keep nothing
    }
    for (const KeptArc& ka : kept_arcs(cons)) {
      add_arc(c, ka, k, kNoSphere, ArcKind::Silhouette,
              ka.id0 == kNoBreak ? -1 : silhouette_vertex(k, std::uint32_t(ka.id0), c.at(ka.t0)),
              ka.id1 == kNoBreak ? -1 : silhouette_vertex(k, std::uint32_t(ka.id1), c.at(ka.t1)));
      ++s_.exposed_silhouette_arcs;
    }
  }

  int crease_vertex(std::uint32_t k, std::uint32_t j, int id, const Eigen::Vector3d& approx) {
    if (id == kNoBreak) return -1;
    if (id == -1) return silhouette_vertex(k, j, approx);
    if (id == -2) return silhouette_vertex(j, k, approx);
    std::array<std::uint32_t, 3> t{k, j, std::uint32_t(id)};
    std::sort(t.begin(), t.end());
    const auto& sp = s_.particle.spheres;
    Eigen::Vector3d pts[2];
    if (triple_points(sp[t[0]], sp[t[1]], sp[t[2]], pts) == 0) pts[0] = pts[1] = approx;
    const int which = (pts[0] - approx).squaredNorm() <= (pts[1] - approx).squaredNorm() ? 0 : 1;
    return vertex_for({t[0], t[1], t[2], std::uint32_t(which)}, pts[which], {t[0], t[1], t[2]});
  }

  // Where the crease of (k, l) meets the silhouette of k: sphere k ∩ radical plane ∩ rim plane.
  int silhouette_vertex(std::uint32_t k, std::uint32_t l, const Eigen::Vector3d& approx) {
    const auto& sp = s_.particle.spheres;
    const Eigen::Vector3d f = sp[l].centre - sp[k].centre;
    const double d = f.norm();
    const Eigen::Vector3d n1 = f / d;
    const double c1 = n1.dot(sp[k].centre) +
                      (d * d + sp[k].radius * sp[k].radius - sp[l].radius * sp[l].radius) / (2 * d);
    const double a = sp[k].centre.norm(), r = sp[k].radius;
    const Eigen::Vector3d n2 = sp[k].centre / a;
    const double c2 = a - r * r / a;
    Eigen::Vector3d pts[2];
    if (sphere_two_planes(sp[k], n1, c1, n2, c2, pts) == 0) pts[0] = pts[1] = approx;
    const int which = (pts[0] - approx).squaredNorm() <= (pts[1] - approx).squaredNorm() ? 0 : 1;
    return vertex_for({k, l, kNoSphere, std::uint32_t(which)}, pts[which], {k, l, kNoSphere});
  }

  int vertex_for(std::array<std::uint32_t, 4> key, const Eigen::Vector3d& p,
                 std::array<std::uint32_t, 3> spheres) {
    auto it = vertex_ids_.find(key);
    if (it != vertex_ids_.end()) return it->second;
    const int id = int(s_.vertices.size());
    s_.vertices.push_back({p, spheres});
    vertex_ids_.emplace(key, id);
    return id;
  }

  OuterSurface s_;
  std::vector<bool> buried_;
  std::map<std::array<std::uint32_t, 4>, int> vertex_ids_;
};

}  // namespace

OuterSurface outer_surface(const Particle& p) { return Builder(p, false).build(); }

OuterSurface union_surface(const Particle& p) { return Builder(p, true).build(); }

bool crease_folds(const Sphere& a, const Sphere& b, const std::vector<const Sphere*>& others, const MovedBall* moved) {
  const auto c = crease_circle(a, b);
  if (!c) return false;
  const FoldFacing ff = fold_facing(*c, a, b);
  if (fold_impossible(ff)) return false;
  // The pieces folded_pieces counts, decided with an early exit: the facing constraints first,
  // since they reject most of the circle before the balls are tested.
  thread_local std::vector<TrigConstraint> f;
  auto folds = [&](bool a_away) {
    f.clear();
    if (moved) {
      f.push_back(inside_ball(*c, moved->from));
      f.push_back(outside_ball(*c, moved->to, 0));
    }
    push_fold_side(ff, a_away, f);
    const std::size_t lead = f.size();
    for (const Sphere* s : others) f.push_back(outside_ball(*c, *s, 0));
    return arcs::any_kept(f, lead);
  };
  return (ff.outside_b && folds(true)) || (ff.outside_a && folds(false));
}

bool silhouette_exposed(const Sphere& k, const std::vector<const Sphere*>& others, const MovedBall* moved) {
  const auto circle = silhouette_circle(k);
  if (!circle) return false;
  thread_local std::vector<TrigConstraint> cons;  // reused: this runs for every trial of the optimiser
  cons.clear();
  if (moved) {  // first: they leave little or nothing of the circle to examine
    cons.push_back(inside_ball(*circle, moved->from));
    cons.push_back(outside_ball(*circle, moved->to, 0));
  }
  const std::size_t lead = cons.size();
  for (const Sphere* s : others) cons.push_back(outside_ball(*circle, *s, 0));
  return arcs::any_kept(cons, lead);
}

bool on_patch(const OuterSurface& s, std::uint32_t k, const Eigen::Vector3d& p) {
  const auto& sp = s.particle.spheres;
  if (s.patches[k].state == PatchState::Buried) return false;
  for (std::uint32_t l : s.neighbours[k])
    if ((p - sp[l].centre).squaredNorm() < sp[l].radius * sp[l].radius) return false;
  if (!s.union_boundary && sp[k].centre.norm() > sp[k].radius && (p - sp[k].centre).dot(p) < 0.0) return false;
  return true;
}

RadialGraphReport check_radial_graph(const OuterSurface& s, const RayCaster& caster,
                                     int probes_per_patch) {
  RadialGraphReport r;
  r.exposed_silhouette_arcs = s.exposed_silhouette_arcs;
  r.overhang_crease_arcs = s.overhang_crease_arcs;
  const auto& sp = s.particle.spheres;
  const double R = s.particle.enveloping_radius;
  bool o_covered = false;  // O strictly inside some subsphere: a surface through O is then buried there
  for (const Sphere& b : sp) o_covered = o_covered || b.radius - b.centre.norm() > 1e-12 * R;
  for (std::uint32_t k = 0; k < sp.size() && !o_covered; ++k)
    if (std::abs(sp[k].centre.norm() - sp[k].radius) <= 1e-12 * R) {
      r.surface_through_o = k;
      break;
    }
  // Decided exactly already: the probes would only cross-check a verdict that cannot change
  // (and cost a ray per probe: 6·10⁵ for a random clump of 10⁴ balls).
  if (r.surface_through_o >= 0 || r.exposed_silhouette_arcs > 0 || r.overhang_crease_arcs > 0) {
    r.radial_graph = false;
    return r;
  }
  std::vector<Eigen::Vector3d> pts;
  const std::size_t tries = std::size_t(16) * std::max(1, probes_per_patch);
  const auto nodes = fibonacci_nodes(tries);
  for (std::uint32_t k = 0; k < sp.size(); ++k) {
    if (!s.integrable(k)) continue;
    int found = 0;
    for (std::size_t i = 0; i < tries && found < probes_per_patch; ++i) {
      const Eigen::Vector3d p = sp[k].centre + sp[k].radius * nodes[i];
      if (p.norm() > 0 && on_patch(s, k, p)) {
        pts.push_back(p);
        ++found;
      }
    }
  }
  std::vector<Eigen::Vector3d> dirs(pts.size());
  for (std::size_t i = 0; i < pts.size(); ++i) dirs[i] = pts[i].normalized();
  std::vector<double> rho(dirs.size());
  caster.cast(dirs, rho);
  r.probes = pts.size();
  // A merged near-duplicate may reach up to kNearDuplicate·r beyond the patch it was merged into.
  double tol = 1e-12 * R;
  if (s.merged_near_duplicates)
    for (const auto& sph : sp) tol = std::max(tol, 4 * kNearDuplicate * sph.radius);
  for (std::size_t i = 0; i < pts.size(); ++i)
    if (rho[i] > pts[i].norm() + tol) ++r.pocket_probes;
  r.radial_graph = r.surface_through_o < 0 && r.exposed_silhouette_arcs == 0 && r.overhang_crease_arcs == 0 &&
                   r.pocket_probes == 0;
  return r;
}

std::string RadialGraphReport::summary() const {
  if (radial_graph) return "the outer boundary is a closed radial graph from O";
  std::ostringstream o;
  o << "the outer boundary is not a closed radial graph from O:";
  const char* sep = "";
  if (surface_through_o >= 0) {
    o << " spheres[" << surface_through_o << "]'s surface passes through O, which no other subsphere contains (rays from O"
      << " leave the particle at O)";
    sep = ";";
  }
  if (exposed_silhouette_arcs) {
    o << " " << exposed_silhouette_arcs << " exposed subsphere silhouette arc(s) (cliffs or holes)";
    sep = ";";
  }
  if (overhang_crease_arcs) {
    o << sep << " " << overhang_crease_arcs << " overhanging crease arc(s)";
    sep = ";";
  }
  if (pocket_probes) o << sep << " " << pocket_probes << " of " << probes << " probe points lie under an overhang";
  return o.str();
}

}  // namespace qsphere
