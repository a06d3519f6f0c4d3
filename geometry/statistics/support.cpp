// The support function's owner regions. Region k is built from the
// ties with its candidate neighbours (kept arcs of the tie circles, as the outer surface keeps its
// creases), certified against every other subsphere by a bounding cap, then integrated in the
// frame with pole +z, where both measures have closed-form meridian integrals: W(θ) = (1 − cos θ)/4π
// (solid angle) and θ/2π² (the paper's angles); a zonal band is bounded by pieces of the region's
// arcs and arcs of its level circles, on which W holds too. A boundary through −z is handled by
// the wedge it leaves there.
// Normalised units (R = 1). Thread-safety: pure functions.
#include "geometry/statistics/support.hpp"

#include <tbb/parallel_for.h>

#include <Eigen/Geometry>
#include <algorithm>
#include <array>
#include <cmath>
#include <limits>
#include <map>
#include <numeric>

#include "geometry/arrangement/circle_constraints.hpp"
#include "geometry/base/error.hpp"
#include "geometry/arrangement/patch_integral.hpp"
#include "geometry/arrangement/sphere_intersection.hpp"
#include "geometry/arrangement/sphere_neighbours.hpp"
#include "geometry/statistics/support_ties.hpp"

namespace qsphere {

namespace {

using namespace support_ties;  // the names both halves of the support use

// A region's certification margin: a subsphere is left out only when it loses to k by at least
// this much (/R) on the whole bounding cap, so rounding can never hide a boundary.
constexpr double kCertifyMargin = 1e-12;
// First candidates of a region: the subspheres with the nearest centres.
constexpr std::size_t kSeedNeighbours = 16;


SupportPoint support_of(const Particle& p, const Eigen::Vector3d& d) {
  SupportPoint s;
  double h1 = -std::numeric_limits<double>::infinity(), h2 = h1;
  for (std::uint32_t k = 0; k < p.spheres.size(); ++k) {
    const double h = p.spheres[k].centre.dot(d) + p.spheres[k].radius;
    if (h > h1) {  // strict: the lowest index wins a tie
      h2 = h1;
      s.runner_up = s.owner;
      h1 = h;
      s.owner = k;
    } else if (h > h2) {
      h2 = h;
      s.runner_up = k;
    }
  }
  s.h = h1;
  s.gap = h1 - h2;
  s.contact = p.spheres[s.owner].centre + p.spheres[s.owner].radius * d;
  return s;
}

// The tie circle of k and j on the unit sphere, (X_k − X_j)·d = R_j − R_k, axis from j towards k
// so region k lies on the left in +t; nullopt when one of them always wins.
std::optional<Circle3> tie_circle(const Sphere& k, const Sphere& j) {
  const Eigen::Vector3d w = k.centre - j.centre;
  const double n = w.norm(), c = j.radius - k.radius;
  if (!(n > 0) || !(std::abs(c) < n)) return std::nullopt;
  const double h = c / n;
  return make_circle(w / n * h, w, std::sqrt(std::max(0.0, 1 - h * h)));
}


// A constraint that vanishes on the whole circle: l ties with k exactly where j does.
bool vanishes(const TrigConstraint& g) { return std::abs(g.A) <= 1e-12 && std::abs(g.B) <= 1e-12 && std::abs(g.C) <= 1e-12; }

bool wins_all(const std::vector<Sphere>& s, std::uint32_t k, const std::vector<std::uint32_t>& against,
              const Eigen::Vector3d& d) {
  const double hk = s[k].centre.dot(d) + s[k].radius;
  for (std::uint32_t l : against)
    if (s[l].centre.dot(d) + s[l].radius > hk) return false;
  return true;
}

// The boundary of region k against `cand`: the kept arcs of each tie circle. When another
// subsphere ties with k on the same circle, the circle is kept once (for the lower index) if both
// keep k on the same side, and the region is empty (it lies on the circle) if they face apart:
// `flat` is then set.
struct BoundaryArc {
  std::uint32_t j;
  Circle3 circle;
  KeptArc arc;
};
std::vector<BoundaryArc> boundary_of(const std::vector<Sphere>& s, std::uint32_t k, const std::vector<std::uint32_t>& cand,
                                     bool& flat) {
  std::vector<BoundaryArc> out;
  std::vector<TrigConstraint> cons;
  flat = false;
  for (std::uint32_t j : cand) {
    const auto c = tie_circle(s[k], s[j]);
    if (!c) continue;
    cons.clear();
    bool drop = false;
    for (std::uint32_t l : cand) {
      if (l == j) continue;
      const TrigConstraint g = beats(*c, s[k], s[l], int(l));
      if (!vanishes(g)) {
        cons.push_back(g);
        continue;
      }
      if ((s[k].centre - s[l].centre).dot(s[k].centre - s[j].centre) < 0) {
        flat = true;  // k wins only on the circle itself: measure zero
        return {};
      }
      drop = drop || l < j;  // the same tie twice: the lower index keeps it
    }
    if (drop) continue;
    for (const KeptArc& a : kept_arcs(cons)) out.push_back({j, *c, a});
  }
  return out;
}


// Region k exactly: candidates grow until every other subsphere loses to k by the margin on a cap
// that contains the region.
struct Region {
  std::vector<std::uint32_t> cand;
  std::vector<BoundaryArc> boundary;
  bool whole = false, empty = false;
};
Region region_of(const std::vector<Sphere>& s, const std::vector<bool>& dom, std::uint32_t k) {
  const std::size_t n = s.size();
  Region r;
  if (dom[k]) {
    r.empty = true;
    return r;
  }
  std::vector<std::pair<double, std::uint32_t>> near;
  for (std::uint32_t j = 0; j < n; ++j)
    if (j != k && !dom[j]) near.push_back({(s[j].centre - s[k].centre).squaredNorm(), j});
  const std::size_t seed = std::min(kSeedNeighbours, near.size());
  std::partial_sort(near.begin(), near.begin() + seed, near.end());
  for (std::size_t i = 0; i < seed; ++i) r.cand.push_back(near[i].second);
  std::sort(r.cand.begin(), r.cand.end());
  const Eigen::Vector3d probe = s[k].centre.norm() > 0 ? Eigen::Vector3d(s[k].centre.normalized()) : Eigen::Vector3d::UnitZ();
  for (;;) {
    bool flat = false;
    r.boundary = boundary_of(s, k, r.cand, flat);
    Eigen::Vector3d centre = probe;
    double radius = kPi;
    r.whole = r.empty = false;
    if (flat) {
      r.empty = true;
      return r;  // more constraints only shrink it
    }
    if (r.boundary.empty()) {
      // No boundary: the region (so far) is the whole sphere or nothing.
      if (!wins_all(s, k, r.cand, probe)) {
        r.empty = true;
        return r;  // more constraints only shrink it
      }
      r.whole = true;
    } else {
      Eigen::Vector3d sum = Eigen::Vector3d::Zero();
      for (const auto& b : r.boundary)
        for (double t : {b.arc.t0, 0.5 * (b.arc.t0 + b.arc.t1), b.arc.t1}) sum += b.circle.at(t);
      if (sum.norm() > 1e-9) centre = sum.normalized();
      double lo = 1;  // smallest centre·d on the boundary
      for (const auto& b : r.boundary) lo = std::min(lo, min_dot_on_arc(b.circle, b.arc.t0, b.arc.t1, centre));
      // The angle from the centre peaks on the boundary unless the region holds −centre.
      radius = wins_all(s, k, r.cand, -centre) ? kPi : std::acos(std::clamp(lo, -1.0, 1.0));
    }
    std::vector<std::uint32_t> add;
    for (std::uint32_t l = 0; l < n; ++l) {
      if (l == k || dom[l] || std::binary_search(r.cand.begin(), r.cand.end(), l)) continue;
      const Eigen::Vector3d w = s[k].centre - s[l].centre;
      const double wn = w.norm(), need = s[l].radius - s[k].radius + kCertifyMargin;
      double least;  // min of w·d over the cap
      if (!(wn > 0)) least = 0;
      else {
        const double alpha = std::acos(std::clamp(w.dot(centre) / wn, -1.0, 1.0));
        least = wn * std::cos(std::min(kPi, alpha + radius));
      }
      if (least < need) add.push_back(l);
    }
    if (add.empty()) return r;
    r.cand.insert(r.cand.end(), add.begin(), add.end());
    std::sort(r.cand.begin(), r.cand.end());
  }
}

}  // namespace

SupportPoint support_point(const Particle& p, const Eigen::Vector3d& d) { return support_of(p, d); }

void support_owners(const Particle& p, const DirectionSampler& sampler, std::uint64_t first, std::span<std::uint32_t> owner,
                    std::span<double> h) {
  if (owner.size() != h.size()) throw std::logic_error("support_owners: span sizes differ");
  tbb::parallel_for(std::size_t(0), owner.size(), [&](std::size_t i) {
    const SupportPoint s = support_of(p, sampler(first + i));
    owner[i] = s.owner;
    h[i] = s.h;
  });
}

SupportRegions support_regions(const Particle& p_in) {
  SupportRegions out;
  out.particle = normalised(p_in);
  const auto& s = out.particle.spheres;
  const std::size_t n = s.size();
  // A ball inside another's (R_j − R_k ≥ |X_j − X_k|) never owns: the same rule, near-duplicates
  // included, as the outer surface's buried subspheres.
  const std::vector<bool> dom = buried_spheres(s);
  std::vector<Region> regions(n);
  tbb::parallel_for(std::size_t(0), n, [&](std::size_t k) { regions[k] = region_of(s, dom, std::uint32_t(k)); });
  out.neighbours.resize(n);
  out.patches.resize(n);
  for (std::uint32_t k = 0; k < n; ++k) {
    out.dominated += dom[k];
    out.neighbours[k] = regions[k].cand;
    Patch& P = out.patches[k];
    P.centre = Eigen::Vector3d::Zero();
    P.radius = 1;
    P.pole = Eigen::Vector3d::UnitZ();
    P.state = dom[k] ? PatchState::Buried : PatchState::Covered;
  }
  // Each region keeps its own copy of its boundary arcs (left = k, right = the subsphere tying
  // across): a tie seen twice (coincident circles) is then still the region's own, and the two
  // sides of an arc are integrated each from its own region, as they would be from a shared one.
  std::map<std::array<std::uint32_t, 4>, int> vertex_ids;
  auto vertex = [&](std::uint32_t k, std::uint32_t j, int id, const Eigen::Vector3d& approx) {
    if (id == kNoBreak || id < 0) return -1;
    std::array<std::uint32_t, 3> t{k, j, std::uint32_t(id)};
    std::sort(t.begin(), t.end());
    // The two directions where all three tie: the unit sphere on two tie planes.
    auto plane = [&](std::uint32_t a, std::uint32_t b, Eigen::Vector3d& nrm) {
      const Eigen::Vector3d w = s[a].centre - s[b].centre;
      nrm = w.normalized();
      return (s[b].radius - s[a].radius) / w.norm();
    };
    Eigen::Vector3d n1, n2, pts[2];
    const double c1 = plane(t[0], t[1], n1), c2 = plane(t[0], t[2], n2);
    if (sphere_two_planes(Sphere{Eigen::Vector3d::Zero(), 1.0}, n1, c1, n2, c2, pts) == 0) pts[0] = pts[1] = approx;
    const std::uint32_t which = (pts[0] - approx).squaredNorm() <= (pts[1] - approx).squaredNorm() ? 0 : 1;
    const std::array<std::uint32_t, 4> key{t[0], t[1], t[2], which};
    if (const auto it = vertex_ids.find(key); it != vertex_ids.end()) return it->second;
    const int v = int(out.vertices.size());
    out.vertices.push_back({pts[which], {t[0], t[1], t[2]}});
    vertex_ids.emplace(key, v);
    return v;
  };
  for (std::uint32_t k = 0; k < n; ++k)
    for (const BoundaryArc& b : regions[k].boundary) {
      PatchArc a;
      a.circle = b.circle;
      a.t0 = b.arc.t0;
      a.t1 = b.arc.t1;
      a.left = k;
      a.right = b.j;
      a.kind = ArcKind::Crease;
      a.v0 = vertex(k, b.j, b.arc.id0, b.circle.at(b.arc.t0));
      a.v1 = vertex(k, b.j, b.arc.id1, b.circle.at(b.arc.t1));
      out.arcs.push_back(a);
    }
  for (std::uint32_t a = 0; a < out.arcs.size(); ++a) out.patches[out.arcs[a].left].arcs.push_back(a);
  for (std::uint32_t k = 0; k < n; ++k) {
    if (dom[k]) continue;
    if (!out.patches[k].arcs.empty()) out.patches[k].state = PatchState::Bounded;
    else if (regions[k].whole) out.patches[k].state = PatchState::Whole;
  }
  // Green's whole-sphere term needs the directions at −z inside each region: all, none, or the
  // wedge a boundary through −z leaves (a tie circle through −z, a vertex at −z).
  for (std::uint32_t k = 0; k < n; ++k) {
    if (!out.integrable(k)) continue;
    Patch& P = out.patches[k];
    const patch::Frame F(P);
    const Wedge wd = wedge_at(-P.pole, F.b1, F.b2, region_constraints(s, k, out.neighbours[k]));
    P.antipole = wd.full;
    if (!wd.full && !wd.empty) {
      P.wedge_from = wd.from;
      P.wedge_to = wd.to;
    }
  }
  return out;
}

bool owns(const SupportRegions& s, std::uint32_t k, const Eigen::Vector3d& d) {
  if (s.patches[k].state == PatchState::Buried) return false;
  return wins_all(s.particle.spheres, k, s.neighbours[k], d);
}

std::pair<double, double> axis_range(const SupportRegions& s, std::uint32_t k, const Eigen::Vector3d& a) {
  double lo = 1, hi = -1;
  if (owns(s, k, a)) hi = 1;
  if (owns(s, k, -a)) lo = -1;
  for (std::uint32_t ai : s.patches[k].arcs) {
    const PatchArc& arc = s.arcs[ai];
    lo = std::min(lo, min_dot_on_arc(arc.circle, arc.t0, arc.t1, a));
    hi = std::max(hi, -min_dot_on_arc(arc.circle, arc.t0, arc.t1, -a));
  }
  return {lo, hi};
}


}  // namespace qsphere
