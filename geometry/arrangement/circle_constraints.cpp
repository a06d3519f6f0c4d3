// Sub-arcs of a circle where trigonometric constraints hold. Radians. Thread-safety: pure.
#include "geometry/arrangement/circle_constraints.hpp"

#include <algorithm>
#include <cmath>
#include <numbers>

namespace qsphere::arcs {

namespace {
constexpr double kTwoPi = 2.0 * std::numbers::pi;
}  // namespace


double wrap(double t) {
  t = std::fmod(t, kTwoPi);
  return t < 0 ? t + kTwoPi : t;
}

void trig_crossings(double A, double B, double C, double t0, double t1, std::vector<double>& out) {
  const TrigRoots r = trig_roots(A, B, C);
  if (!r.cuts) return;
  for (double t : {r.phi + r.delta, r.phi - r.delta}) {
    const double u = t - kTwoPi * std::floor((t - t0) / kTwoPi);  // into [t0, t0 + 2π)
    if (u > t0 && u < t1) out.push_back(u);
  }
}

namespace {
struct Break {
  double t;
  int id;
};
}  // namespace

std::vector<KeptArc> kept_arcs(const std::vector<TrigConstraint>& cons) {
  std::vector<Break> br;
  for (const auto& g : cons) {
    const TrigRoots r = trig_roots(g.A, g.B, g.C);
    if (!r.cuts) continue;
    br.push_back({wrap(r.phi + r.delta), g.id});
    br.push_back({wrap(r.phi - r.delta), g.id});
  }
  // cos t and sin t once per test point, not once per constraint (the same values as eval).
  auto holds = [&](double t) {
    const double c = std::cos(t), s = std::sin(t);
    for (const auto& g : cons)
      if (g.A * c + g.B * s - g.C < 0.0) return false;
    return true;
  };
  std::vector<KeptArc> out;
  if (br.empty()) {
    if (holds(0.0)) out.push_back({0.0, kTwoPi, kNoBreak, kNoBreak});
    return out;
  }
  std::sort(br.begin(), br.end(), [](const Break& a, const Break& b) { return a.t < b.t; });
  const std::size_t n = br.size();
  std::vector<char> keep(n);
  for (std::size_t i = 0; i < n; ++i) {
    const double a = br[i].t, b = i + 1 < n ? br[i + 1].t : br[0].t + kTwoPi;
    keep[i] = holds(0.5 * (a + b));
  }
  // Maximal runs of kept pieces, walking once round from a rejected one (a breakpoint between two
  // kept pieces is no vertex: a constraint that touches without cutting).
  std::size_t first_rejected = n;
  for (std::size_t i = 0; i < n && first_rejected == n; ++i)
    if (!keep[i]) first_rejected = i;
  if (first_rejected == n) {
    out.push_back({0.0, kTwoPi, kNoBreak, kNoBreak});
    return out;
  }
  auto emit = [&](std::size_t a, std::size_t b) {
    const std::size_t e = (b + 1) % n;
    // A run of pieces of zero length (breakpoints that coincide exactly, two constraints crossing
    // at one point: a triangle's corner on its circumcircle) is no arc; without this test its end
    // equals its start and would wrap to a whole circle.
    bool length = false;
    for (std::size_t i = a;; i = (i + 1) % n) {
      const double next = i + 1 < n ? br[i + 1].t : br[0].t + kTwoPi;
      length = length || next > br[i].t;
      if (i == b) break;
    }
    if (!length) return;
    double t1 = br[e].t;
    if (t1 <= br[a].t) t1 += kTwoPi;
    out.push_back({br[a].t, t1, br[a].id, br[e].id});
  };
  bool in_run = false;
  std::size_t run_start = 0, run_end = 0;
  for (std::size_t k = 1; k <= n; ++k) {
    const std::size_t i = (first_rejected + k) % n;
    if (keep[i]) {
      if (!in_run) run_start = i;
      in_run = true;
      run_end = i;
    } else if (in_run) {
      emit(run_start, run_end);
      in_run = false;
    }
  }
  return out;
}

namespace {
bool any_kept_of(const TrigConstraint* cons, std::size_t n) {
  thread_local std::vector<double> br;  // reused: this runs for every trial of the optimiser
  br.clear();
  for (std::size_t i = 0; i < n; ++i) {
    const TrigRoots r = trig_roots(cons[i].A, cons[i].B, cons[i].C);
    if (!r.cuts) continue;
    br.push_back(wrap(r.phi + r.delta));
    br.push_back(wrap(r.phi - r.delta));
  }
  auto holds = [&](double t) {
    const double c = std::cos(t), s = std::sin(t);
    for (std::size_t i = 0; i < n; ++i)
      if (cons[i].A * c + cons[i].B * s - cons[i].C < 0.0) return false;
    return true;
  };
  if (br.empty()) return holds(0.0);
  std::sort(br.begin(), br.end());
  for (std::size_t i = 0; i < br.size(); ++i) {
    const double b = i + 1 < br.size() ? br[i + 1] : br[0] + kTwoPi;
    if (!(b > br[i])) continue;  // a zero-length piece, as kept_arcs drops it
    if (holds(0.5 * (br[i] + b))) return true;
  }
  return false;
}
}  // namespace

bool any_kept(const std::vector<TrigConstraint>& cons, std::size_t lead) {
  // The lead constraints alone hold on a superset of where all hold: nowhere there, nowhere at all
  // (up to pieces of measure zero, which kept_arcs does not report either).
  if (lead > 0 && lead < cons.size() && !any_kept_of(cons.data(), lead)) return false;
  return any_kept_of(cons.data(), cons.size());
}

TrigConstraint outside_ball(const Circle3& c, const Sphere& s, int id) {
  const Eigen::Vector3d w = c.centre - s.centre;
  return {2 * c.radius * w.dot(c.e1), 2 * c.radius * w.dot(c.e2),
          -(w.squaredNorm() + c.radius * c.radius - s.radius * s.radius), id};
}

bool fails_everywhere(const TrigConstraint& g) {
  // max_t g = √(A² + B²) − C; the margin covers the rounding of hypot and of g's evaluation in
  // kept_arcs (a few ulps of max(|A|, |B|, |C|)), so the early exit never changes a result.
  const double R = std::hypot(g.A, g.B);
  return g.C > R + 1e-12 * std::max(R, std::abs(g.C));
}

void ArcClipper::add(const TrigConstraint& g) {
  if (pieces_.empty()) return;
  constexpr double kMargin = 1e-6;  // rad: ≫ the ≤ ~3e-8 rad error of acos near ±1 in double
  const double R = std::hypot(g.A, g.B);
  if (R == 0.0) {  // constant: −C everywhere
    if (g.C > 0.0) pieces_.clear();
    return;
  }
  if (!(R > 0.0) || g.C <= -R) return;  // holds everywhere, or NaN (kept_arcs rejects nothing for it)
  if (fails_everywhere(g)) {
    pieces_.clear();
    return;
  }
  // Here −R < C ≤ R (1 + 1e-12): two roots, or (C ≥ R) a touch at φ.
  const TrigRoots r = trig_roots(g.A, g.B, g.C);
  const double phi = r.cuts ? r.phi : std::atan2(g.B, g.A);
  const double half = (r.cuts ? r.delta : 0.0) + kMargin;
  if (half >= std::numbers::pi) return;
  const double lo = wrap(phi - half), hi = lo + 2 * half;
  if (hi <= kTwoPi) {
    intersect(lo, hi);
  } else {  // the arc wraps through 0: [lo, 2π) ∪ [0, hi − 2π]
    std::vector<std::pair<double, double>> saved = pieces_;
    intersect(lo, kTwoPi);
    std::vector<std::pair<double, double>> first = pieces_;
    pieces_ = std::move(saved);
    intersect(0.0, hi - kTwoPi);
    pieces_.insert(pieces_.end(), first.begin(), first.end());
  }
}

void ArcClipper::intersect(double lo, double hi) {
  next_.clear();
  for (const auto& [a, b] : pieces_) {
    const double l = std::max(a, lo), h = std::min(b, hi);
    if (l <= h) next_.push_back({l, h});
  }
  pieces_.swap(next_);
}

bool common_outside(const Circle3& c, const std::vector<Sphere>& spheres, std::span<const std::uint32_t> a,
                    std::span<const std::uint32_t> b, std::vector<TrigConstraint>& out) {
  ArcClipper clip;
  std::size_t i = 0, j = 0;
  while (i < a.size() && j < b.size()) {
    if (a[i] < b[j]) ++i;
    else if (b[j] < a[i]) ++j;
    else {
      out.push_back(outside_ball(c, spheres[a[i]], int(a[i])));
      clip.add(out.back());
      if (clip.empty()) return false;
      ++i;
      ++j;
    }
  }
  return true;
}

}  // namespace qsphere::arcs
