// Sub-arcs of a circle where trigonometric constraints hold. Radians. Thread-safety: pure.
#include "geometry/circle_constraints.hpp"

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

namespace {
struct Break {
  double t;
  int id;
};
}  // namespace

std::vector<KeptArc> kept_arcs(const std::vector<TrigConstraint>& cons) {
  std::vector<Break> br;
  for (const auto& g : cons) {
    const double R = std::hypot(g.A, g.B);
    if (!(R > 0.0) || std::abs(g.C) >= R) continue;  // no sign change (tangency has measure 0)
    const double phi = std::atan2(g.B, g.A), delta = std::acos(g.C / R);
    br.push_back({wrap(phi + delta), g.id});
    br.push_back({wrap(phi - delta), g.id});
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
    const TrigConstraint& g = cons[i];
    const double R = std::hypot(g.A, g.B);
    if (!(R > 0.0) || std::abs(g.C) >= R) continue;
    const double phi = std::atan2(g.B, g.A), delta = std::acos(g.C / R);
    br.push_back(wrap(phi + delta));
    br.push_back(wrap(phi - delta));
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

}  // namespace qsphere::arcs
