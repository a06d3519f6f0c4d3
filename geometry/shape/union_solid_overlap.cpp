// |U ∩ M| for a union of balls and a mesh solid: ∂U's faces cut to the parts inside M, closed by
// the circles where the spheres cross M's triangles, integrated on the spheres; ∂M's triangles
// inside U integrated in their planes. The caller's unit and frame. Thread-safety: pure functions.
#include "geometry/shape/union_solid_overlap.hpp"

#include <Eigen/Geometry>
#include <algorithm>
#include <array>
#include <memory>
#include <cmath>
#include <limits>
#include <numbers>
#include <vector>

#include "geometry/arrangement/circle_constraints.hpp"
#include "geometry/arrangement/patch_integral.hpp"
#include "geometry/mesh/triangle_measures.hpp"
#include "geometry/shape/triangle_union_area.hpp"
#include "geometry/base/error.hpp"
#include "geometry/union/outer_surface.hpp"

namespace qsphere {

// Named, not anonymous: SolidOverlapper::Impl holds these types (GCC's -Wsubobject-linkage).
namespace solid_overlap_detail {

struct Tri {
  Eigen::Vector3d a, b, c, nu, lo, hi;
  Eigen::Vector3d mid;  // the vertices' mean, and `reach` the farthest vertex from it: a
  double reach = 0;     // bounding ball that rejects the balls not reaching the triangle
};

// Whether ball s cannot reach triangle T (their bounding balls are apart, with a margin of
// 1e-12 of the sizes so a touching ball is still examined exactly).
bool out_of_reach(const Sphere& s, const Tri& T) {
  const double d = s.radius + T.reach;
  return (s.centre - T.mid).squaredNorm() > d * d * (1 + 1e-12);
}

// The volume term (1/3) ∫_P x·n dA of a patch P on carrier (X, r), in closed form:
//     (r²/3) (r Ω_P + X·N_P),  Ω_P = Σ_arcs ∫ p·(u × du) / (1 + p·u) + [−p ∈ P] 4π,  N_P = ½ Σ_arcs ∫ u × du,
// u the unit normal along the boundary (walked with P on the left), p the patch's pole: the
// solid angle by the azimuth form (1 − cos θ) dφ about p, the vector area by Stokes. On a circle
// arc u(t) = m + ρ(cos t e1 + sin t e2) both are elementary: u × du = (ρ m × c'(t) + ρ² e1 × e2) dt,
// and the solid angle's integrand is (A0 + A1 cos t + A2 sin t) / (D0 + D1 cos t + D2 sin t),
// D > 0 since −p is off the arc (robust_pole keeps it 0.05 rad away). Where the circle is nearly
// centred on p's axis (R = |(D1, D2)| small), the closed form's split cancels: that arc is
// integrated by Gauss–Kronrod on the same rational integrand (smooth there: D ≈ D0).
struct ArcVolume {
  double omega = 0, err = 0;
  Eigen::Vector3d N = Eigen::Vector3d::Zero();
};

ArcVolume arc_volume_terms(const Eigen::Vector3d& X, double r, const Eigen::Vector3d& p, const Circle3& C, double t0,
                           double t1, double budget) {
  ArcVolume out;
  const Eigen::Vector3d m = (C.centre - X) / r, e3 = C.e1.cross(C.e2);
  const double rho = C.radius / r, dt = t1 - t0;
  const Eigen::Vector3d c0 = std::cos(t0) * C.e1 + std::sin(t0) * C.e2, c1 = std::cos(t1) * C.e1 + std::sin(t1) * C.e2;
  out.N = 0.5 * (rho * m.cross(c1 - c0) + rho * rho * dt * e3);
  const Eigen::Vector3d w = p.cross(m);
  const double A0 = rho * rho * p.dot(e3), A1 = rho * C.e2.dot(w), A2 = -rho * C.e1.dot(w);
  const double D0 = 1 + p.dot(m), D1 = rho * p.dot(C.e1), D2 = rho * p.dot(C.e2);
  const double R2 = D1 * D1 + D2 * D2, R = std::sqrt(R2);
  constexpr double eps = std::numeric_limits<double>::epsilon();
  if (R > 1e-3 * D0 && D0 > R) {
    const double lambda = (A1 * D1 + A2 * D2) / R2, mu = (A1 * D2 - A2 * D1) / R2;
    const double beta = std::atan2(D2, D1), k = std::sqrt((D0 - R) * (D0 + R)), q = std::sqrt((D0 - R) / (D0 + R));
    // ∫ ds / (D0 + R cos s) = (2/k) (atan(q tan(s/2)) + π m) with s = s' + 2π m, s' ∈ [−π, π):
    // continuous across s = π. The atan of the tangent as atan2 of the half angle's sine and
    // cosine, so an end at s ≈ π (the circle's point nearest −p) rounds to the same value on
    // either side of the period's seam instead of jumping by π there.
    const auto F = [&](double t) {
      const double sh = t - beta, m = std::floor((sh + std::numbers::pi) / (2 * std::numbers::pi)), s1 = sh - 2 * std::numbers::pi * m;
      return (2 / k) * (std::atan2(q * std::sin(0.5 * s1), std::cos(0.5 * s1)) + std::numbers::pi * m);
    };
    const double Dt0 = D0 + D1 * std::cos(t0) + D2 * std::sin(t0), Dt1 = D0 + D1 * std::cos(t1) + D2 * std::sin(t1);
    const double J = F(t1) - F(t0), lg = std::log(Dt1 / Dt0), a = lambda * dt, b = mu * lg, c = (A0 - lambda * D0) * J;
    out.omega = a + b + c;
    out.err = 64 * eps * (std::abs(a) + std::abs(b) + std::abs(c) + std::abs(A0 - lambda * D0) * 2 * std::numbers::pi / k);
    return out;
  }
  auto f = [&](double t, double* v) { v[0] = (A0 + A1 * std::cos(t) + A2 * std::sin(t)) / (D0 + D1 * std::cos(t) + D2 * std::sin(t)); };
  double sum = 0, err = 0, work[4];
  patch::adaptive_gk(f, t0, t1, budget, 0, 1, &sum, &err, work);
  out.omega = sum;
  out.err = err;
  return out;
}

// Every integrable patch's volume term and error, and its solid angle and vector area on the
// unit sphere (Ω_P, N_P: the area r² Ω_P and ∫ n dA = r² N_P, for the gradient). Patches in
// parallel, each on its own.
struct PatchVolume {
  double value = 0, error = 0, omega = 0;
  Eigen::Vector3d N = Eigen::Vector3d::Zero();
};

// With `inside` (the patch's membership test), each patch's antipole flag is decided here, from
// the same closed forms: the winding ∮dφ = ½ Σ (ω_p − ω_−p) over the arcs (1/(1 − x²) split into
// 1/(1 + x) and 1/(1 − x): the solid-angle integrands about p and about −p) equals
// 2π([p ∈ P] − [−p ∈ P]), and [p ∈ P] is the one point test (a patch without arcs tests −p).
// Without it, the flags already set are used.
void patch_volumes(const PatchArrangement& A, double per_use, std::vector<PatchVolume>& out,
                   const PatchMembership* inside = nullptr) {
  out.assign(A.patches.size(), {});
  tbb::parallel_for(std::size_t(0), A.patches.size(), [&](std::size_t k) {
    if (!A.integrable(std::uint32_t(k))) return;
    const Patch& P = A.patches[k];
    double omega = 0, omega_anti = 0, err = 0;
    Eigen::Vector3d N = Eigen::Vector3d::Zero(), gap = Eigen::Vector3d::Zero();
    for (std::uint32_t ai : P.arcs) {
      const PatchArc& arc = A.arcs[ai];
      const double sign = arc.left == k ? 1.0 : -1.0;
      const ArcVolume t = arc_volume_terms(P.centre, P.radius, P.pole, arc.circle, arc.t0, arc.t1, per_use);
      omega += sign * t.omega;
      N += sign * t.N;
      err += t.err;
      // (end − start from the circle's own frame: no rounding of a far centre in the sum)
      gap += sign * arc.circle.radius * ((std::cos(arc.t1) - std::cos(arc.t0)) * arc.circle.e1 +
                                         (std::sin(arc.t1) - std::sin(arc.t0)) * arc.circle.e2);
      if (inside) omega_anti += sign * arc_volume_terms(P.centre, P.radius, -P.pole, arc.circle, arc.t0, arc.t1, per_use).omega;
    }
    bool antipole = P.antipole;
    if (inside) {
      const Eigen::Vector3d top = P.centre + P.radius * P.pole, bottom = P.centre - P.radius * P.pole;
      if (P.arcs.empty()) antipole = (*inside)(std::uint32_t(k), bottom);
      else antipole = std::lround(((*inside)(std::uint32_t(k), top) ? 1.0 : 0.0) - 0.5 * (omega - omega_anti) / (2 * std::numbers::pi)) == 1;
    }
    if (antipole) omega += 4 * std::numbers::pi;
    // A check of the arrangement, not of the integrals: closed loops return to their start
    // (Σ ± (end − start) = 0 over the arcs) and a solid angle lies in [0, 4π]. An open boundary
    // (a builder's failure) makes Green's sum depend on the pole: no bound holds, and the error
    // says so (infinite) rather than a plausible value passing as exact.
    const double tol = 1e-7 * double(P.arcs.size() + 1);
    if (!(gap.norm() <= tol * P.radius) || !(omega >= -tol && omega <= 4 * std::numbers::pi + tol)) err = INFINITY;  // NaN fails too
    const double r = P.radius, r2 = r * r;
    out[k].value = r2 / 3 * (r * omega + P.centre.dot(N));
    out[k].error = r2 / 3 * (r * err + 64 * std::numeric_limits<double>::epsilon() * P.centre.norm() * (N.norm() + 1) * double(P.arcs.size() + 1));
    out[k].omega = omega;
    out[k].N = N;
  });
}

bool boxes_overlap(const Eigen::Vector3d& lo0, const Eigen::Vector3d& hi0, const Eigen::Vector3d& lo1, const Eigen::Vector3d& hi1) {
  return !((hi0.array() < lo1.array()).any() || (lo0.array() > hi1.array()).any());
}

// The triangles binned by their bounding boxes in a uniform grid (about one triangle per cell),
// for the triangles near a box and for inside tests by ray parity. Read-only after building; each
// caller brings its own Visit (the stamps that report each triangle once).
struct Visit {
  std::vector<std::uint64_t> stamp;
  std::uint64_t epoch = 0;
};

class TriangleGrid {
 public:
  TriangleGrid(const std::vector<Tri>& tris, const SolidMesh& m) : tris_(tris), m_(m) {
    lo_ = Eigen::Vector3d::Constant(INFINITY);
    hi_ = -lo_;
    for (const Tri& t : tris) lo_ = lo_.cwiseMin(t.lo), hi_ = hi_.cwiseMax(t.hi);
    const Eigen::Vector3d ext = (hi_ - lo_).cwiseMax(1e-300);
    const double cell = std::cbrt(ext.prod() / double(std::max<std::size_t>(1, tris.size())));
    for (int a = 0; a < 3; ++a) n_[a] = int(std::clamp(std::ceil(ext[a] / std::max(cell, 1e-300)), 1.0, 128.0));
    cells_.assign(std::size_t(n_[0]) * n_[1] * n_[2], {});
    for (std::uint32_t t = 0; t < tris.size(); ++t) {
      const auto a = index(tris[t].lo), b = index(tris[t].hi);
      for (int i = a[0]; i <= b[0]; ++i)
        for (int j = a[1]; j <= b[1]; ++j)
          for (int k = a[2]; k <= b[2]; ++k) cells_[flat(i, j, k)].push_back(t);
    }
  }
  Visit visit() const { return {std::vector<std::uint64_t>(tris_.size(), 0), 0}; }
  /// This thread's stamps, reused from call to call instead of a triangle-sized allocation per
  /// evaluation: epochs only grow, so stamps an earlier query (of any grid) left never match.
  /// Not for a query nested in an in_box callback (none is).
  Visit& scratch() const {
    thread_local Visit v;
    if (v.stamp.size() < tris_.size()) v = visit();
    return v;
  }
  /// Calls f(t) once for each triangle whose box overlaps [lo, hi]. Not reentrant (a stamp).
  template <class F>
  void in_box(Visit& v, const Eigen::Vector3d& lo, const Eigen::Vector3d& hi, F&& f) const {
    if (!boxes_overlap(lo, hi, lo_, hi_)) return;
    const std::uint64_t epoch = ++v.epoch;
    const auto a = index(lo), b = index(hi);
    // A box over many cells (a large ball's: mostly the solid's empty inside) costs more in
    // cells than a scan of the triangles' boxes in order, which reports each once as well.
    const double cells = double(b[0] - a[0] + 1) * double(b[1] - a[1] + 1) * double(b[2] - a[2] + 1);
    if (cells > 0.25 * double(tris_.size())) {
      for (std::uint32_t t = 0; t < tris_.size(); ++t)
        if (boxes_overlap(lo, hi, tris_[t].lo, tris_[t].hi)) f(t);
      return;
    }
    for (int i = a[0]; i <= b[0]; ++i)
      for (int j = a[1]; j <= b[1]; ++j)
        for (int k = a[2]; k <= b[2]; ++k)
          for (std::uint32_t t : cells_[flat(i, j, k)]) {
            if (v.stamp[t] == epoch) continue;
            v.stamp[t] = epoch;
            if (boxes_overlap(lo, hi, tris_[t].lo, tris_[t].hi)) f(t);
          }
  }
  /// The distance from p to the surface when below `reach`, else `reach`.
  double distance_within(Visit& v, const Eigen::Vector3d& p, double reach) const {
    double d = reach;
    const Eigen::Vector3d r = Eigen::Vector3d::Constant(reach);
    in_box(v, p - r, p + r, [&](std::uint32_t t) { d = std::min(d, point_triangle_distance(p, tris_[t].a, tris_[t].b, tris_[t].c)); });
    return d;
  }
  /// Whether p is inside the solid: the parity of a ray's crossings along +x, else (when that ray
  /// passes within rounding of an edge or a vertex, as it does in a mesh's symmetry planes) +y,
  /// else +z, else the exact winding number (p on a face, or every axis grazing an edge).
  /// Without stamps (so callers may run it concurrently): a triangle listed in several cells
  /// along the ray counts only in the cell that holds its crossing point.
  bool inside(const Eigen::Vector3d& p) const {
    if ((p.array() < lo_.array()).any() || (p.array() > hi_.array()).any()) return false;
    for (int axis = 0; axis < 3; ++axis) {
      const int parity = ray_parity(p, axis);
      if (parity >= 0) return parity == 1;
    }
    return inside_solid(m_, p);
  }

 private:
  // The parity (0 or 1) of the crossings of the ray from p along +axis, or −1 when the ray passes
  // within rounding of an edge or a vertex or p lies on a face (then another ray decides).
  int ray_parity(const Eigen::Vector3d& p, int axis) const {
    const int u = (axis + 1) % 3, v = (axis + 2) % 3;
    const auto start = index(p);
    std::array<int, 3> c = start;
    int crossings = 0;
    for (int i = start[axis]; i < n_[axis]; ++i) {
      c[axis] = i;
      for (std::uint32_t t : cells_[flat(c[0], c[1], c[2])]) {
        const Tri& T = tris_[t];
        if (T.hi[axis] < p[axis] || T.lo[u] > p[u] || T.hi[u] < p[u] || T.lo[v] > p[v] || T.hi[v] < p[v]) continue;
        // The (u, v) barycentric signs, then the crossing's coordinate along the axis.
        const double w0 = orient(T.b, T.c, p, u, v), w1 = orient(T.c, T.a, p, u, v), w2 = orient(T.a, T.b, p, u, v);
        const double scale = 1e-12 * ((T.hi - T.lo).squaredNorm() + 1e-300);
        if (std::abs(w0) < scale || std::abs(w1) < scale || std::abs(w2) < scale) return -1;
        if ((w0 > 0) != (w1 > 0) || (w1 > 0) != (w2 > 0)) continue;
        const double x = (w0 * T.a[axis] + w1 * T.b[axis] + w2 * T.c[axis]) / (w0 + w1 + w2);
        if (std::abs(x - p[axis]) < 1e-12 * (std::abs(x) + std::abs(p[axis]) + 1e-300)) return -1;
        // Its cell, clamped to the cells the triangle is listed in (x may round past its box).
        const int home = std::clamp(cell(axis, x), std::max(start[axis], cell(axis, T.lo[axis])), cell(axis, T.hi[axis]));
        if (x > p[axis] && home == i) ++crossings;
      }
    }
    return crossings % 2;
  }
  static double orient(const Eigen::Vector3d& a, const Eigen::Vector3d& b, const Eigen::Vector3d& p, int u, int v) {
    return (a[u] - p[u]) * (b[v] - p[v]) - (a[v] - p[v]) * (b[u] - p[u]);
  }
  int cell(int a, double x) const {
    return int(std::clamp(std::floor((x - lo_[a]) / (hi_[a] - lo_[a] + 1e-300) * n_[a]), 0.0, double(n_[a] - 1)));
  }
  std::array<int, 3> index(const Eigen::Vector3d& x) const { return {cell(0, x[0]), cell(1, x[1]), cell(2, x[2])}; }
  std::size_t flat(int i, int j, int k) const { return (std::size_t(i) * n_[1] + j) * n_[2] + k; }
  const std::vector<Tri>& tris_;
  const SolidMesh& m_;
  Eigen::Vector3d lo_, hi_;
  int n_[3] = {1, 1, 1};
  std::vector<std::vector<std::uint32_t>> cells_;
};

// Whether x (on the plane of triangle a, b, c, unit normal nu) lies in the closed triangle.
bool in_triangle(const Eigen::Vector3d& x, const Eigen::Vector3d& a, const Eigen::Vector3d& b, const Eigen::Vector3d& c,
                 const Eigen::Vector3d& nu) {
  return nu.dot((b - a).cross(x - a)) >= 0 && nu.dot((c - b).cross(x - b)) >= 0 && nu.dot((a - c).cross(x - c)) >= 0;
}

// The integration pole of a patch whose arcs are `arcs`: the first direction whose pole and
// antipole both clear every arc's circle by kClear rad (angular distance on the carrier, as its
// sine) and the mesh's surface by sin(kClear) of the radius, trying the builder's own pole, then 8 off-lattice and
// 26 lattice directions; if none clears, the one that clears most. So no arc passes through
// either and their inside tests are not taken on the surface: meshes and clumps built on axes
// put arcs (and mesh vertices) at the builder's ±z otherwise.
// The candidates after the builder's pole: off-lattice first (structured inputs rarely align
// with them), then the lattice.
const std::vector<Eigen::Vector3d>& pole_candidates() {
  static const std::vector<Eigen::Vector3d> cand = [] {
    std::vector<Eigen::Vector3d> c;
    const double g = (1 + std::sqrt(5.0)) / 2;
    for (int sx : {-1, 1})
      for (int sy : {-1, 1})
        for (int sz : {-1, 1}) c.push_back(Eigen::Vector3d(sx * 1.0, sy * g, sz * g * g).normalized());
    for (int i = -1; i <= 1; ++i)
      for (int j = -1; j <= 1; ++j)
        for (int k = -1; k <= 1; ++k)
          if (i || j || k) c.push_back(Eigen::Vector3d(i, j, k).normalized());
    return c;
  }();
  return cand;
}
constexpr double kClear = 0.05;  // rad from every arc, and 0.05 of the radius from the surface

Eigen::Vector3d robust_pole(const Patch& P, const std::vector<PatchArc>& all, const std::vector<std::uint32_t>& arcs,
                            const TriangleGrid& grid, Visit& visit) {
  // Each circle as its axis and angular radius α about it (cos α, sin α): the angular distance
  // of a direction at angle θ from the axis is |θ − α|, scored by |sin(θ − α)| where cos(θ − α)
  // > 0 (else it is more than a right angle away), without an acos per circle and candidate.
  struct Ring {
    Eigen::Vector3d axis;
    double ca, sa;
  };
  thread_local std::vector<Ring> rings;
  rings.clear();
  for (std::uint32_t ai : arcs) {
    const Circle3& C = all[ai].circle;
    const double along = (C.centre - P.centre).dot(C.axis), h = std::hypot(C.radius, along);
    if (h > 0) rings.push_back({C.axis, along / h, C.radius / h});
  }
  std::vector<Eigen::Vector3d> cand{P.pole};
  cand.insert(cand.end(), pole_candidates().begin(), pole_candidates().end());
  Eigen::Vector3d best = P.pole;
  double best_score = -1;
  const double clear = std::sin(kClear);
  for (const Eigen::Vector3d& d : cand) {
    double score = 1;
    for (const Ring& g : rings)
      for (const double c : {d.dot(g.axis), -d.dot(g.axis)}) {
        const double sn = std::sqrt(std::max(0.0, 1 - c * c));
        if (c * g.ca + sn * g.sa > 0) score = std::min(score, std::abs(sn * g.ca - c * g.sa));
      }
    if (score <= best_score + 1e-12) continue;  // the surface distance cannot raise it
    for (const double sgn : {1.0, -1.0}) {
      const double reach = 0.25 * P.radius;
      score = std::min(score, grid.distance_within(visit, P.centre + sgn * P.radius * d, reach) / P.radius);
    }
    if (score > best_score + 1e-12) best_score = score, best = d;
    if (best_score >= clear) break;
  }
  return best;
}

}  // namespace solid_overlap_detail

struct SolidOverlapper::Impl {
  SolidMesh mesh;  // in the frame (x − mid) / L
  Eigen::Vector3d mid = Eigen::Vector3d::Zero();
  double L = 1, volume = 0, volume_error = 0;
  std::vector<solid_overlap_detail::Tri> tris;
  std::unique_ptr<solid_overlap_detail::TriangleGrid> grid;
};

SolidOverlapper::SolidOverlapper(const SolidMesh& m) : impl_(std::make_unique<Impl>()) {
  using namespace solid_overlap_detail;
  Impl& I = *impl_;
  const SolidMassProperties mp = solid_mass_properties(m);
  I.volume = mp.volume;
  I.volume_error = mp.volume_error;
  // The union builders work near a unit ball: the mesh's box centre and half-diagonal are the frame.
  Eigen::Vector3d lo = m.vertices.empty() ? Eigen::Vector3d::Zero() : m.vertices[0], hi = lo;
  for (const auto& v : m.vertices) lo = lo.cwiseMin(v), hi = hi.cwiseMax(v);
  I.mid = 0.5 * (lo + hi);
  I.L = std::max(0.5 * (hi - lo).norm(), 1e-300);
  I.mesh = m;
  for (auto& v : I.mesh.vertices) v = (v - I.mid) / I.L;
  for (const auto& t : I.mesh.triangles) {
    Tri r{I.mesh.vertices[t[0]], I.mesh.vertices[t[1]], I.mesh.vertices[t[2]], {}, {}, {}, {}, 0.0};
    r.nu = (r.b - r.a).cross(r.c - r.a).normalized();
    r.lo = r.a.cwiseMin(r.b).cwiseMin(r.c);
    r.hi = r.a.cwiseMax(r.b).cwiseMax(r.c);
    r.mid = (r.a + r.b + r.c) / 3;
    r.reach = std::sqrt(std::max({(r.a - r.mid).squaredNorm(), (r.b - r.mid).squaredNorm(), (r.c - r.mid).squaredNorm()}));
    I.tris.push_back(r);
  }
  I.grid = std::make_unique<TriangleGrid>(I.tris, I.mesh);
}

SolidOverlapper::~SolidOverlapper() = default;

double SolidOverlapper::solid_volume() const { return impl_->volume; }

bool SolidOverlapper::contains(const Eigen::Vector3d& p) const { return impl_->grid->inside((p - impl_->mid) / impl_->L); }

double SolidOverlapper::distance_to_surface(const Eigen::Vector3d& p, double guess) const {
  const Impl& I = *impl_;
  const Eigen::Vector3d q = (p - I.mid) / I.L;
  solid_overlap_detail::Visit& visit = I.grid->scratch();
  // The nearest triangle lies within the first reach that finds one nearer than the reach; the
  // mesh fits in a ball of radius 1 about the origin, so a reach of |q| + 2 holds every triangle.
  for (double reach = guess > 0 ? 1.02 * guess / I.L + 1e-12 : 0.05;; reach *= 2) {
    const double far = q.norm() + 2;
    const double d = I.grid->distance_within(visit, q, std::min(reach, far));
    if (d < reach || reach >= far) return d * I.L;
  }
}

UnionSolidOverlap union_solid_overlap(std::span<const Sphere> balls, const SolidMesh& m, double tol) {
  return SolidOverlapper(m)(balls, tol);
}

namespace solid_overlap_detail {

// Sums of one sphere's part of the union's boundary (normalised frame): its exposed patch's
// volume term (for |U|) and the part of it inside M (for |U ∩ M|), with error estimates.
struct SphereSums {
  double whole = 0, whole_err = 0, curved = 0, curved_err = 0;
  double omega_all = 0, omega_in = 0;  // solid angles of the exposed patch and of its part in M
  Eigen::Vector3d n_all = Eigen::Vector3d::Zero(), n_in = Eigen::Vector3d::Zero();  // their vector areas
};

// The sums of the spheres with want[k] of the union `surface` against the triangles (their grid).
void boundary_sums(const std::vector<Tri>& tris, const TriangleGrid& grid, const OuterSurface& surface,
                   const std::vector<char>& want, double per_use, std::vector<SphereSums>& out) {
  const auto& sp = surface.particle.spheres;  // as the builder kept them (near-duplicates merged)
  out.assign(sp.size(), {});
  std::vector<PatchVolume> pv;
  patch_volumes(surface, per_use, pv);
  for (std::size_t k = 0; k < sp.size(); ++k)
    if (want[k]) out[k].whole = pv[k].value, out[k].whole_err = pv[k].error, out[k].omega_all = pv[k].omega, out[k].n_all = pv[k].N;
  // The cut arrangement: ∂U on each wanted sphere, reduced to its part inside M. One patch per
  // sphere (its whole exposed part, however many faces), not union_faces' faces: each patch gets
  // a new pole below, and a face's arcs alone need not close where the builder left a
  // zero-length arc at a point where four spheres meet (a symmetric clump's axis), which made
  // Green's sum depend on the pole; every sphere's arcs together always close.
  PatchArrangement A;
  A.patches = surface.patches;
  for (std::uint32_t k = 0; k < A.patches.size(); ++k) {
    A.patches[k].arcs.clear();
    if (!want[k] && A.integrable(k)) A.patches[k].state = PatchState::Covered;  // not integrated here
  }
  std::vector<double> cuts;
  Visit& visit = grid.scratch();
  // ∂U's crease arcs, cut where they cross a triangle; the pieces inside M kept.
  for (const PatchArc& arc : surface.arcs) {
    const bool to_left = arc.left != kNoPatch && want[arc.left], to_right = arc.right != kNoPatch && want[arc.right];
    if (!to_left && !to_right) continue;
    const Circle3& C = arc.circle;
    cuts.assign({arc.t0, arc.t1});
    // The circle's box (its reach along each axis is r·√(1 − a_i²)): no crossing without overlap.
    const Eigen::Vector3d reach = C.radius * (Eigen::Vector3d::Ones() - C.axis.cwiseAbs2()).cwiseMax(0.0).cwiseSqrt();
    grid.in_box(visit, C.centre - reach, C.centre + reach, [&](std::uint32_t ti) {
      const Tri& T = tris[ti];
      const std::size_t before = cuts.size();
      arcs::trig_crossings(C.radius * T.nu.dot(C.e1), C.radius * T.nu.dot(C.e2), -T.nu.dot(C.centre - T.a), arc.t0, arc.t1, cuts);
      for (std::size_t i = before; i < cuts.size();)
        if (in_triangle(C.at(cuts[i]), T.a, T.b, T.c, T.nu)) ++i;
        else cuts.erase(cuts.begin() + std::ptrdiff_t(i));
    });
    std::sort(cuts.begin(), cuts.end());
    for (std::size_t i = 0; i + 1 < cuts.size(); ++i) {
      if (!(cuts[i + 1] > cuts[i])) continue;
      if (!grid.inside(C.at(0.5 * (cuts[i] + cuts[i + 1])))) continue;
      PatchArc piece = arc;
      piece.t0 = cuts[i];
      piece.t1 = cuts[i + 1];
      piece.v0 = piece.v1 = -1;
      const auto idx = std::uint32_t(A.arcs.size());
      A.arcs.push_back(piece);
      if (to_left) A.patches[piece.left].arcs.push_back(idx);
      if (to_right) A.patches[piece.right].arcs.push_back(idx);
    }
  }
  // The circles where each sphere crosses a triangle, inside the triangle and outside the other
  // balls, M on their left (axis −ν: the side towards the solid's inside).
  std::vector<arcs::TrigConstraint> cons;
  for (std::uint32_t k = 0; k < sp.size(); ++k) {
    if (!A.integrable(k)) continue;
    const Sphere& S = sp[k];
    const Eigen::Vector3d rr = Eigen::Vector3d::Constant(S.radius);
    grid.in_box(visit, S.centre - rr, S.centre + rr, [&](std::uint32_t ti) {
      const Tri& T = tris[ti];
      if (out_of_reach(S, T)) return;
      const double h = T.nu.dot(S.centre - T.a);
      const double rho2 = S.radius * S.radius - h * h;
      if (!(rho2 > 0)) return;
      // A triangle inside the closed ball (its vertices are: the ball is convex) meets the
      // sphere at most in vertices: no arc. Most triangles near a large ball are such.
      const double r2 = S.radius * S.radius;
      if ((T.a - S.centre).squaredNorm() <= r2 && (T.b - S.centre).squaredNorm() <= r2 && (T.c - S.centre).squaredNorm() <= r2) return;
      // Nor does a triangle wholly outside the closed ball (its nearest point beyond r, with a
      // relative margin so a tangent one is still clipped exactly).
      if (point_triangle_distance(S.centre, T.a, T.b, T.c) > S.radius * (1 + 1e-12)) return;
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
        arc.left = k;
        const auto idx = std::uint32_t(A.arcs.size());
        A.arcs.push_back(arc);
        A.patches[k].arcs.push_back(idx);
      }
    });
  }
  for (Patch& P : A.patches) {
    if (P.state == PatchState::Whole && !P.arcs.empty()) P.state = PatchState::Bounded;
    if (P.state != PatchState::Whole && P.state != PatchState::Bounded) continue;
    P.pole = robust_pole(P, A.arcs, P.arcs, grid, visit);
    P.wedge_from = P.wedge_to = 0;  // no arc passes through the new antipole
  }
  // On sphere k's exposed part (outside every neighbour ball) and inside M.
  const auto exposed = [&](std::uint32_t k, const Eigen::Vector3d& p) {
    for (std::uint32_t j : surface.neighbours[k])
      if ((p - sp[j].centre).squaredNorm() < sp[j].radius * sp[j].radius) return false;
    return true;
  };
  const PatchMembership in_patch = [&](std::uint32_t k, const Eigen::Vector3d& p) { return exposed(k, p) && grid.inside(p); };
  patch_volumes(A, per_use, pv, &in_patch);  // (in parallel: grid.inside keeps no stamps)
  for (std::size_t k = 0; k < sp.size(); ++k)
    if (want[k]) out[k].curved = pv[k].value, out[k].curved_err = pv[k].error, out[k].omega_in = pv[k].omega, out[k].n_in = pv[k].N;
}

// ∂M inside U on one triangle: (1/3) ∫ x·ν dA = (1/3)(ν·a) |T ∩ U|, `near` the balls whose boxes
// meet the triangle's; and its rounding bound.
std::pair<double, double> planar_term(const Tri& T, std::span<const Sphere> all_near) {
  thread_local std::vector<Sphere> near;
  near.clear();
  bool whole = false;  // inside one closed ball: the whole triangle (the ball is convex)
  for (const Sphere& S : all_near) {
    if (out_of_reach(S, T) || point_triangle_distance(S.centre, T.a, T.b, T.c) > S.radius * (1 + 1e-12)) continue;
    near.push_back(S);
    const double r2 = S.radius * S.radius;
    whole = whole || ((T.a - S.centre).squaredNorm() <= r2 && (T.b - S.centre).squaredNorm() <= r2 &&
                      (T.c - S.centre).squaredNorm() <= r2);
  }
  if (near.empty()) return {0.0, 0.0};
  const double area = whole ? 0.5 * (T.b - T.a).cross(T.c - T.a).norm() : triangle_area_inside_balls(T.a, T.b, T.c, near);
  return {T.nu.dot(T.a) * area / 3,
          64 * std::numeric_limits<double>::epsilon() * std::abs(T.nu.dot(T.a)) * (T.hi - T.lo).squaredNorm()};
}

bool balls_meet(const Sphere& a, const Sphere& b) {
  const double s = a.radius + b.radius;
  return (a.centre - b.centre).squaredNorm() <= s * s * (1 + 1e-12);
}

Particle normalised_particle(std::span<const Sphere> balls) {
  Particle q;
  double reach = 0;
  for (const Sphere& s : balls) {
    q.spheres.push_back(s);
    reach = std::max(reach, s.centre.norm() + s.radius);
  }
  q.enveloping_radius = std::max(1.0, reach);
  return q;
}

}  // namespace solid_overlap_detail

// The per-sphere and per-triangle terms; the sums in index order (so a state reached by moves
// and one built afresh add the same numbers the same way).
struct SolidOverlapState::Data {
  const SolidOverlapper::Impl* solid = nullptr;
  double per_use = 0;
  std::vector<Sphere> balls;  // normalised frame
  std::vector<solid_overlap_detail::SphereSums> sphere;
  std::vector<std::pair<double, double>> planar;  // per triangle: value, rounding bound
  std::vector<std::vector<std::uint32_t>> near;   // per triangle: balls whose boxes meet its box, increasing
  UnionSolidOverlap now, trial;
  // The last proposal: its ball, the spheres and triangles it recomputed.
  std::size_t trial_k = 0;
  Sphere trial_ball;
  std::vector<std::uint32_t> trial_spheres, trial_tris;
  // The trial's values where it recomputed them (stamped with its epoch), sized once.
  std::vector<solid_overlap_detail::SphereSums> trial_sphere;
  std::vector<std::pair<double, double>> trial_planar;
  std::vector<std::uint64_t> sphere_stamp, tri_stamp;
  std::uint64_t epoch = 0;
  std::vector<std::vector<std::uint32_t>> trial_near;
  bool has_trial = false;

  // The sums in index order, the trial's values where stamped with `at` (0: the current state's).
  UnionSolidOverlap total(std::uint64_t at) const {
    const double L3 = solid->L * solid->L * solid->L;
    double whole = 0, curved = 0, planar_sum = 0, err = 0;
    for (std::size_t k = 0; k < sphere.size(); ++k) {
      const auto& x = at && sphere_stamp[k] == at ? trial_sphere[k] : sphere[k];
      whole += x.whole, curved += x.curved, err += x.whole_err + x.curved_err;
    }
    for (std::size_t t = 0; t < planar.size(); ++t) {
      const auto& [v, e] = at && tri_stamp[t] == at ? trial_planar[t] : planar[t];
      planar_sum += v, err += e;
    }
    UnionSolidOverlap out;
    out.solid_volume = solid->volume;
    out.union_volume = whole * L3;
    out.common = (curved + planar_sum) * L3;
    out.union_only = out.union_volume - out.common;
    out.solid_only = out.solid_volume - out.common;
    out.symmetric_difference = out.union_only + out.solid_only;
    out.error = err * L3 + solid->volume_error;
    return out;
  }
};

namespace {
// Ball k's box against triangle t's.
bool ball_box_meets(const Sphere& s, const solid_overlap_detail::Tri& t) {
  const Eigen::Vector3d rr = Eigen::Vector3d::Constant(s.radius);
  return solid_overlap_detail::boxes_overlap(s.centre - rr, s.centre + rr, t.lo, t.hi);
}
}  // namespace

SolidOverlapState::SolidOverlapState(const SolidOverlapper& solid, std::span<const Sphere> balls, double tol)
    : d_(std::make_unique<Data>()) {
  using namespace solid_overlap_detail;
  Data& D = *d_;
  const auto& I = *solid.impl_;
  D.solid = &I;
  const double L3 = I.L * I.L * I.L;
  D.per_use = tol / L3;
  for (const Sphere& s : balls) D.balls.push_back({(s.centre - I.mid) / I.L, s.radius / I.L});
  D.sphere.assign(D.balls.size(), {});
  D.planar.assign(I.tris.size(), {0.0, 0.0});
  D.near.assign(I.tris.size(), {});
  if (!D.balls.empty()) {
    const OuterSurface surface = union_surface(normalised_particle(D.balls));
    boundary_sums(I.tris, *I.grid, surface, std::vector<char>(D.balls.size(), 1), D.per_use, D.sphere);
    Visit& visit = I.grid->scratch();
    for (std::uint32_t k = 0; k < D.balls.size(); ++k) {
      const Eigen::Vector3d rr = Eigen::Vector3d::Constant(D.balls[k].radius);
      I.grid->in_box(visit, D.balls[k].centre - rr, D.balls[k].centre + rr, [&](std::uint32_t t) { D.near[t].push_back(k); });
    }
    std::vector<Sphere> near;
    for (std::size_t t = 0; t < I.tris.size(); ++t) {
      if (D.near[t].empty()) continue;
      near.clear();
      for (std::uint32_t k : D.near[t]) near.push_back(D.balls[k]);
      D.planar[t] = planar_term(I.tris[t], near);
    }
  }
  D.trial_sphere.assign(D.balls.size(), {});
  D.trial_planar.assign(I.tris.size(), {0.0, 0.0});
  D.sphere_stamp.assign(D.balls.size(), 0);
  D.tri_stamp.assign(I.tris.size(), 0);
  D.now = D.total(0);
}

SolidOverlapState::~SolidOverlapState() = default;

const UnionSolidOverlap& SolidOverlapState::current() const { return d_->now; }

std::vector<Sphere> SolidOverlapState::balls() const {
  const Data& D = *d_;
  std::vector<Sphere> out;
  for (const Sphere& s : D.balls) out.push_back({D.solid->mid + D.solid->L * s.centre, D.solid->L * s.radius});
  return out;
}

UnionSolidOverlap SolidOverlapState::propose(std::size_t k, const Sphere& b) {
  using namespace solid_overlap_detail;
  Data& D = *d_;
  const auto& I = *D.solid;
  D.has_trial = false;  // until this proposal is complete (a throw below leaves nothing to accept)
  require(k < D.balls.size(), "SolidOverlapState", "k", "no such ball");
  const Sphere old = D.balls[k], now{(b.centre - I.mid) / I.L, b.radius / I.L};
  std::vector<Sphere> balls = D.balls;
  balls[k] = now;
  // The spheres whose boundary can change: k and every ball meeting k before or after.
  std::vector<char> affected(balls.size(), 0);
  affected[k] = 1;
  for (std::size_t j = 0; j < balls.size(); ++j)
    if (j != k && (balls_meet(balls[j], old) || balls_meet(balls[j], now))) affected[j] = 1;
  // Their union with every ball meeting one of them: all that shapes their patches.
  std::vector<std::uint32_t> affected_list;
  for (std::uint32_t j = 0; j < balls.size(); ++j)
    if (affected[j]) affected_list.push_back(j);
  std::vector<char> local = affected;
  for (std::size_t j = 0; j < balls.size(); ++j) {
    if (local[j]) continue;
    for (std::uint32_t a : affected_list)
      if (balls_meet(balls[j], balls[a])) {
        local[j] = 1;
        break;
      }
  }
  std::vector<std::uint32_t> ids;  // local index → ball
  std::vector<Sphere> part;
  std::vector<char> want;
  for (std::uint32_t j = 0; j < balls.size(); ++j)
    if (local[j]) ids.push_back(j), part.push_back(balls[j]), want.push_back(affected[j]);
  std::vector<SphereSums> sums;
  boundary_sums(I.tris, *I.grid, union_surface(normalised_particle(part)), want, D.per_use, sums);
  const std::uint64_t epoch = ++D.epoch;
  D.trial_spheres.clear();
  for (std::size_t i = 0; i < ids.size(); ++i)
    if (want[i]) D.trial_sphere[ids[i]] = sums[i], D.sphere_stamp[ids[i]] = epoch, D.trial_spheres.push_back(ids[i]);
  // The triangles near the old or the new ball: their near lists and planar terms.
  D.trial_tris.clear();
  D.trial_near.clear();
  Visit& visit = I.grid->scratch();
  const auto touch = [&](const Sphere& s) {
    const Eigen::Vector3d rr = Eigen::Vector3d::Constant(s.radius);
    I.grid->in_box(visit, s.centre - rr, s.centre + rr, [&](std::uint32_t t) { D.trial_tris.push_back(t); });
  };
  touch(old);
  touch(now);  // (a separate visit: a triangle near both comes twice; kept once, in order)
  std::sort(D.trial_tris.begin(), D.trial_tris.end());
  D.trial_tris.erase(std::unique(D.trial_tris.begin(), D.trial_tris.end()), D.trial_tris.end());
  std::vector<Sphere> near;
  for (std::uint32_t t : D.trial_tris) {
    std::vector<std::uint32_t> list;
    for (std::uint32_t j : D.near[t])
      if (j != k) list.push_back(j);
    if (ball_box_meets(now, I.tris[t])) list.insert(std::lower_bound(list.begin(), list.end(), std::uint32_t(k)), std::uint32_t(k));
    near.clear();
    for (std::uint32_t j : list) near.push_back(balls[j]);
    D.trial_planar[t] = planar_term(I.tris[t], near);
    D.tri_stamp[t] = epoch;
    D.trial_near.push_back(std::move(list));
  }
  D.trial_k = k;
  D.trial_ball = now;
  D.has_trial = true;
  D.trial = D.total(epoch);
  return D.trial;
}

Eigen::Vector4d SolidOverlapState::gradient(std::size_t k) const {
  const Data& D = *d_;
  require(k < D.balls.size(), "SolidOverlapState", "k", "no such ball");
  // Moving ball k's surface by v_n = δc·n + δr changes |U \ M| by ∫ v_n over its exposed part
  // outside M and |M \ U| by −∫ v_n over the part inside: d|U △ M| = ∫_out v_n − ∫_in v_n.
  const solid_overlap_detail::SphereSums& s = D.sphere[k];
  const double L2 = D.solid->L * D.solid->L, r2 = D.balls[k].radius * D.balls[k].radius;
  const Eigen::Vector3d dc = L2 * r2 * (s.n_all - 2 * s.n_in);
  return {dc.x(), dc.y(), dc.z(), L2 * r2 * (s.omega_all - 2 * s.omega_in)};
}

void SolidOverlapState::accept() {
  Data& D = *d_;
  require(D.has_trial, "SolidOverlapState", "accept", "no proposal to accept");
  D.balls[D.trial_k] = D.trial_ball;
  for (std::uint32_t j : D.trial_spheres) D.sphere[j] = D.trial_sphere[j];
  for (std::size_t i = 0; i < D.trial_tris.size(); ++i) {
    D.planar[D.trial_tris[i]] = D.trial_planar[D.trial_tris[i]];
    D.near[D.trial_tris[i]] = std::move(D.trial_near[i]);
  }
  D.now = D.trial;
  D.has_trial = false;
}

UnionSolidOverlap SolidOverlapper::operator()(std::span<const Sphere> balls, double tol) const {
  // The budget per boundary arc: the total over a generous count of arcs (each sphere's crease
  // arcs and its crossings of the triangles near it are rarely more than a few hundred).
  const double arcs = 256.0 * double(std::max<std::size_t>(1, balls.size()));
  return SolidOverlapState(*this, balls, tol / (2 * arcs)).current();
}

}  // namespace qsphere
