// The Hausdorff brackets (branch and bound on octree cells) and the surface fraction within a
// tolerance (subdivided triangles) between a union of balls and a mesh solid. The caller's unit
// and frame. Thread-safety: pure functions (TBB over triangles, summed in index order).
#include "geometry/shape/shape_distances.hpp"

#include <Eigen/Geometry>
#include <tbb/parallel_for.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <numbers>
#include <queue>
#include <vector>

#include "geometry/base/error.hpp"
#include "geometry/mesh/triangle_measures.hpp"

namespace qsphere {

namespace shape_distance_detail {

// The balls in a uniform grid of cubic cells, each ball listed in the cells its box overlaps:
// every ball that contains p is listed in p's cell, and a ball whose surface lies d from p is
// listed in a cell at most ⌈d / h⌉ rings from p's. The side h: the median radius, raised until
// the listings stay within 16 N + 4096 and at most 128 cells per axis.
class BallGrid {
 public:
  explicit BallGrid(std::span<const Sphere> balls) : balls_(balls) {
    lo_ = Eigen::Vector3d::Constant(INFINITY);
    Eigen::Vector3d hi = -lo_;
    std::vector<double> radii;
    for (const Sphere& b : balls) {
      lo_ = lo_.cwiseMin(b.centre - Eigen::Vector3d::Constant(b.radius));
      hi = hi.cwiseMax(b.centre + Eigen::Vector3d::Constant(b.radius));
      radii.push_back(b.radius);
    }
    std::nth_element(radii.begin(), radii.begin() + radii.size() / 2, radii.end());
    const double extent = std::max((hi - lo_).maxCoeff(), 1e-300);
    h_ = std::max(radii[radii.size() / 2], extent / 128);
    for (;; h_ *= 1.5) {
      double listed = 0;
      for (const Sphere& b : balls) listed += std::pow(std::floor(2 * b.radius / h_) + 2, 3);
      if (listed <= 16.0 * double(balls.size()) + 4096 || extent / h_ < 2) break;
    }
    for (int a = 0; a < 3; ++a) n_[a] = std::max(1, int(std::ceil((hi[a] - lo_[a]) / h_)));
    cells_.assign(std::size_t(n_[0]) * n_[1] * n_[2], {});
    for (std::uint32_t k = 0; k < balls.size(); ++k) {
      const auto a = index(balls[k].centre - Eigen::Vector3d::Constant(balls[k].radius));
      const auto b = index(balls[k].centre + Eigen::Vector3d::Constant(balls[k].radius));
      for (int i = a[0]; i <= b[0]; ++i)
        for (int j = a[1]; j <= b[1]; ++j)
          for (int l = a[2]; l <= b[2]; ++l) cells_[flat(i, j, l)].push_back(k);
    }
  }
  /// min_k |p − x_k| − r_k (the distance to U outside it; minus the depth in the deepest ball
  /// inside), and that ball: rings of cells outwards until no unseen ball can be nearer.
  std::pair<double, std::uint32_t> reach(const Eigen::Vector3d& p) const {
    double best = INFINITY;
    std::uint32_t at = 0;
    const auto c = index(p);
    // p's distance outside the grid's box: every ring nearer than that is empty of reach
    const double outside = (lo_ - p).cwiseMax(p - hi_box()).cwiseMax(0.0).maxCoeff();
    for (int ring = 0;; ++ring) {
      // the nearest point of ring k's cells lies at least (k − 1) h from p (p is inside its own)
      if (best < INFINITY && (ring - 1) * h_ >= best) break;
      if (ring > n_[0] + n_[1] + n_[2] + int(outside / h_) + 2) break;
      bool any = false;
      // the ring's shell only, clipped to the grid: O(ring²) cells, not the whole cube's
      for (int i = std::max(0, c[0] - ring); i <= std::min(n_[0] - 1, c[0] + ring); ++i)
        for (int j = std::max(0, c[1] - ring); j <= std::min(n_[1] - 1, c[1] + ring); ++j) {
          const bool side = std::abs(i - c[0]) == ring || std::abs(j - c[1]) == ring;
          const int step = side || ring == 0 ? 1 : 2 * ring;  // inside the shell's walls: its two caps
          for (int l = c[2] - ring; l <= c[2] + ring; l += step) {
            if (l < 0 || l >= n_[2]) continue;
            any = true;
            for (std::uint32_t k : cells_[flat(i, j, l)]) {
              const double v = (p - balls_[k].centre).norm() - balls_[k].radius;
              if (v < best || (v == best && k < at)) best = v, at = k;
            }
          }
        }
      if (!any && ring > 0 && best < INFINITY) break;
    }
    return {best, at};
  }
  /// The balls k with |p − x_k| − r_k < radius (each once, in index order): every one has a point
  /// within `radius` of p, in a cell at most ⌊radius / h⌋ + 1 rings from p's.
  void near(const Eigen::Vector3d& p, double radius, std::vector<std::uint32_t>& out) const {
    out.clear();
    const auto c = index(p);
    const int rings = int(std::min(std::floor(std::max(radius, 0.0) / h_) + 1, double(n_[0] + n_[1] + n_[2])));
    for (int i = std::max(0, c[0] - rings); i <= std::min(n_[0] - 1, c[0] + rings); ++i)
      for (int j = std::max(0, c[1] - rings); j <= std::min(n_[1] - 1, c[1] + rings); ++j)
        for (int l = std::max(0, c[2] - rings); l <= std::min(n_[2] - 1, c[2] + rings); ++l)
          for (std::uint32_t k : cells_[flat(i, j, l)])
            if ((p - balls_[k].centre).norm() - balls_[k].radius < radius) out.push_back(k);
    std::sort(out.begin(), out.end());
    out.erase(std::unique(out.begin(), out.end()), out.end());
  }
  /// For p inside U: where the ray p + t d (|d| = 1) leaves U. From ball to ball: the farthest
  /// exit among the balls holding the current point (all listed in its cell), until none holds
  /// it beyond its own exit (a line leaves a ball once: at most N steps).
  double exit_along(const Eigen::Vector3d& p, const Eigen::Vector3d& d) const {
    double t = 0;
    for (std::size_t step = 0; step <= balls_.size(); ++step) {
      const Eigen::Vector3d q = p + t * d;
      double next = t;
      for (std::uint32_t k : cells_[flat(index(q))]) {
        const Eigen::Vector3d m = p - balls_[k].centre;
        const double bb = m.dot(d), disc = bb * bb - (m.squaredNorm() - balls_[k].radius * balls_[k].radius);
        if (disc <= 0) continue;
        const double t0 = -bb - std::sqrt(disc), t1 = -bb + std::sqrt(disc);
        if (t0 <= t && t1 > next) next = t1;
      }
      if (!(next > t * (1 + 1e-15) + 1e-300)) break;
      t = next;
    }
    return t;
  }

 private:
  int cell(int a, double x) const { return int(std::clamp(std::floor((x - lo_[a]) / h_), 0.0, double(n_[a] - 1))); }
  std::array<int, 3> index(const Eigen::Vector3d& x) const { return {cell(0, x[0]), cell(1, x[1]), cell(2, x[2])}; }
  std::size_t flat(int i, int j, int l) const { return (std::size_t(i) * n_[1] + j) * n_[2] + l; }
  std::size_t flat(const std::array<int, 3>& c) const { return flat(c[0], c[1], c[2]); }
  Eigen::Vector3d hi_box() const { return lo_ + h_ * Eigen::Vector3d(n_[0], n_[1], n_[2]); }
  std::span<const Sphere> balls_;
  Eigen::Vector3d lo_;
  double h_ = 1;
  int n_[3] = {1, 1, 1};
  std::vector<std::vector<std::uint32_t>> cells_;
};

struct Cell {
  double upper;
  Eigen::Vector3d centre;
  double half;  // half the side
  bool operator<(const Cell& o) const { return upper < o.upper; }
};

// A branch and bound for sup over a set A of a 1-Lipschitz f ≥ 0 (A's box `lo`–`hi`): `value(c,
// δ)` gives f(c), whether c ∈ A, and a bound on f over the cell's points of A (half-diagonal δ
// about c: at most f(c) + δ), or a negative one when the cell cannot hold a point of A with f > 0
// (it is then dropped).
template <class Value>
HausdorffBracket bracket(const Eigen::Vector3d& lo, const Eigen::Vector3d& hi, double tol, double rel, std::size_t max_cells,
                         Value&& value) {
  HausdorffBracket out;
  std::priority_queue<Cell> q;
  const double half = 0.5 * (hi - lo).maxCoeff() * (1 + 1e-12) + 1e-300;
  const double root3 = std::sqrt(3.0);
  struct Valued {
    double f, upper;
    bool in_a;
  };
  // Cells are split in batches of up to 64, their children valued in parallel and taken in
  // order: the same bracket on any thread count.
  std::vector<Cell> batch, children;
  std::vector<Valued> values;
  const auto take = [&](const std::vector<Cell>& cells) {
    values.assign(cells.size(), {});
    tbb::parallel_for(std::size_t(0), cells.size(), [&](std::size_t i) {
      const auto [f, in_a, upper] = value(cells[i].centre, root3 * cells[i].half);
      values[i] = {f, upper, in_a};
    });
    for (std::size_t i = 0; i < cells.size(); ++i) {
      ++out.cells;
      if (values[i].in_a && values[i].f > out.lower) out.lower = values[i].f, out.at = cells[i].centre;
      if (values[i].upper > 0) q.push({values[i].upper, cells[i].centre, cells[i].half});
    }
  };
  take({Cell{0, 0.5 * (lo + hi), half}});
  while (!q.empty()) {
    batch.clear();
    while (!q.empty() && batch.size() < 64 && q.top().upper > out.lower + std::max(tol, rel * out.lower) &&
           out.cells + 8 * (batch.size() + 1) <= max_cells) {
      batch.push_back(q.top());
      q.pop();
    }
    if (batch.empty()) break;
    children.clear();
    for (const Cell& c : batch) {
      const double h = 0.5 * c.half;
      for (int i = 0; i < 8; ++i)
        children.push_back({0, c.centre + h * Eigen::Vector3d(i & 1 ? 1 : -1, i & 2 ? 1 : -1, i & 4 ? 1 : -1), h});
    }
    take(children);
  }
  out.upper = q.empty() ? out.lower : std::max(out.lower, q.top().upper);
  return out;
}

}  // namespace shape_distance_detail

ShapeDistances shape_distances(std::span<const Sphere> balls, const SolidMesh& m, const SolidOverlapper& solid,
                               const ShapeDistanceOptions& o) {
  using namespace shape_distance_detail;
  if (!(o.tol >= 0)) throw InputError("ShapeDistanceOptions", "tol", "must be >= 0");
  if (!(o.rel_tol >= 0)) throw InputError("ShapeDistanceOptions", "rel_tol", "must be >= 0");
  if (!(o.surface_tolerance >= 0)) throw InputError("ShapeDistanceOptions", "surface_tolerance", "must be >= 0");
  if (o.max_cells < 9) throw InputError("ShapeDistanceOptions", "max_cells", "must be at least 9");
  if (o.max_depth < 0 || o.max_depth > 16) throw InputError("ShapeDistanceOptions", "max_depth", "must be from 0 to 16");
  if (balls.empty()) throw InputError("ShapeDistanceOptions", "balls", "needs at least one ball");
  ShapeDistances out;
  const BallGrid grid(balls);
  const double size = std::cbrt(3 * solid.solid_volume() / (4 * std::numbers::pi));
  const double tol = o.tol > 0 ? o.tol : 1e-3 * size;
  // sup_{p ∈ U} d(p, M): cells meeting U (the reach of the nearest ball within δ) and not inside M.
  Eigen::Vector3d ulo = Eigen::Vector3d::Constant(INFINITY), uhi = -ulo;
  for (const Sphere& b : balls)
    ulo = ulo.cwiseMin(b.centre - Eigen::Vector3d::Constant(b.radius)), uhi = uhi.cwiseMax(b.centre + Eigen::Vector3d::Constant(b.radius));
  out.union_to_solid = bracket(ulo, uhi, tol, o.rel_tol, o.max_cells, [&](const Eigen::Vector3d& c, double delta) {
    const double s = grid.reach(c).first;
    const bool in_m = solid.contains(c);
    const double e = solid.distance_to_surface(c, in_m ? 0 : std::max(s, 0.0) + delta);
    // in M at depth e: no point of the cell is more than δ − e outside M
    const double f = in_m ? 0 : e, upper = in_m ? delta - e : e + delta;
    return std::tuple{f, s <= 0, s <= delta ? upper : -1.0};
  });
  // sup_{p ∈ M} d(p, U): cells meeting M and not inside one ball.
  Eigen::Vector3d mlo = m.vertices.front(), mhi = mlo;
  for (const auto& v : m.vertices) mlo = mlo.cwiseMin(v), mhi = mhi.cwiseMax(v);
  out.solid_to_union = bracket(mlo, mhi, tol, o.rel_tol, o.max_cells, [&](const Eigen::Vector3d& c, double delta) {
    const double s = grid.reach(c).first;
    const bool in_m = solid.contains(c);
    const bool meets_m = in_m || solid.distance_to_surface(c, delta) < delta;
    // in U at depth −s: no point of the cell is more than δ + s outside the deepest ball
    return std::tuple{std::max(s, 0.0), in_m, meets_m ? s + delta : -1.0};
  });
  // The surface within τ of ∂U: the undecided pieces split into 4, largest first, round by round,
  // until decided, smaller than 5 % of τ, max_depth deep, or the budget of pieces is spent. Each
  // round's pieces are valued in parallel and summed in order: the same on any thread count.
  const double tau = o.surface_tolerance > 0 ? o.surface_tolerance : 1e-2 * size;
  out.surface.tolerance = tau;
  struct Piece {
    Eigen::Vector3d a, b, c;
    std::uint32_t triangle;
    int depth;
    double area;
  };
  enum Verdict : std::uint8_t { within, outside, open, settled_open };
  const auto judge = [&](const Piece& P) {
    const Eigen::Vector3d g = (P.a + P.b + P.c) / 3;
    const double rho = std::max({(P.a - g).norm(), (P.b - g).norm(), (P.c - g).norm()});
    // the distance from g to ∂U, bracketed [low, high]: exact outside U; inside, the depth in the
    // deepest ball (∂U lies outside every ball) and the nearest exit along three rays
    const auto [s, deepest] = grid.reach(g);
    double low = s, high = s;
    if (s >= 0) {
      // Outside U at g: the piece's exact least s (the balls that can come within reach of it,
      // each by its distance to the triangle) and, s ≤ |p − x_k| − r_k being convex on the
      // piece for each k, its largest no more than the least over the nearest balls of their
      // values at the corners. Where the whole piece is outside U, d(p, ∂U) = s(p) on it, and
      // this bracket is far tighter than g's value ± ρ (s varies little along a piece that
      // follows ∂U).
      thread_local std::vector<std::uint32_t> cand;
      grid.near(g, s + rho, cand);
      double least = INFINITY;
      for (std::uint32_t k : cand) least = std::min(least, point_triangle_distance(balls[k].centre, P.a, P.b, P.c) - balls[k].radius);
      const bool settle = P.depth >= o.max_depth || rho < 5e-2 * tau;
      if (least >= 0) {
        double most = INFINITY;
        for (const std::uint32_t k : {deepest, grid.reach(P.a).second, grid.reach(P.b).second, grid.reach(P.c).second}) {
          const Sphere& b = balls[k];
          most = std::min(most, std::max({(P.a - b.centre).norm(), (P.b - b.centre).norm(), (P.c - b.centre).norm()}) - b.radius);
        }
        if (most <= tau) return within;
        if (least > tau) return outside;
        return settle ? settled_open : open;
      }
      // s < 0 somewhere on the piece and ≥ 0 at g: it crosses ∂U (where s = 0), so no point of
      // it is farther from ∂U than the piece's longest edge.
      const double edge = std::max({(P.b - P.a).norm(), (P.c - P.b).norm(), (P.a - P.c).norm()});
      if (edge <= tau) return within;  // else g's value ± ρ, below
    }
    if (s < 0) {
      const auto& T = m.triangles[P.triangle];
      const Eigen::Vector3d normal = (m.vertices[T[1]] - m.vertices[T[0]]).cross(m.vertices[T[2]] - m.vertices[T[0]]).normalized();
      Eigen::Vector3d radial = g - balls[deepest].centre;
      radial = radial.norm() > 0 ? Eigen::Vector3d(radial.normalized()) : normal;
      low = -s, high = INFINITY;
      for (const Eigen::Vector3d& d : {radial, normal, Eigen::Vector3d(-normal)}) high = std::min(high, grid.exit_along(g, d));
    }
    if (high + rho <= tau) return within;
    if (low - rho > tau) return outside;
    return P.depth >= o.max_depth || rho < 5e-2 * tau ? settled_open : open;
  };
  std::vector<Piece> round;
  double area = 0, within_area = 0, undecided_area = 0;
  for (std::uint32_t t = 0; t < m.triangles.size(); ++t) {
    const auto& T = m.triangles[t];
    const Piece P{m.vertices[T[0]], m.vertices[T[1]], m.vertices[T[2]], t, 0,
                  0.5 * (m.vertices[T[1]] - m.vertices[T[0]]).cross(m.vertices[T[2]] - m.vertices[T[0]]).norm()};
    area += P.area;
    round.push_back(P);
  }
  std::vector<Verdict> verdict;
  std::vector<Piece> open_pieces, next;
  std::size_t spent = 0;
  const std::size_t budget = std::max<std::size_t>(o.max_pieces, m.triangles.size());
  while (!round.empty()) {
    verdict.assign(round.size(), open);
    tbb::parallel_for(std::size_t(0), round.size(), [&](std::size_t i) { verdict[i] = judge(round[i]); });
    spent += round.size();
    for (std::size_t i = 0; i < round.size(); ++i) {
      if (verdict[i] == within) within_area += round[i].area;
      else if (verdict[i] == settled_open) undecided_area += round[i].area;
      else if (verdict[i] == open) open_pieces.push_back(round[i]);
    }
    // the largest open pieces split while the budget lasts; the rest stay undecided
    std::stable_sort(open_pieces.begin(), open_pieces.end(), [](const Piece& x, const Piece& y) { return x.area > y.area; });
    const std::size_t split = std::min(open_pieces.size(), (budget - std::min(budget, spent)) / 4);
    next.clear();
    for (std::size_t i = 0; i < split; ++i) {
      const Piece& P = open_pieces[i];
      const Eigen::Vector3d ab = 0.5 * (P.a + P.b), bc = 0.5 * (P.b + P.c), ca = 0.5 * (P.c + P.a);
      const double q = 0.25 * P.area;
      next.push_back({P.a, ab, ca, P.triangle, P.depth + 1, q});
      next.push_back({ab, P.b, bc, P.triangle, P.depth + 1, q});
      next.push_back({ca, bc, P.c, P.triangle, P.depth + 1, q});
      next.push_back({ab, bc, ca, P.triangle, P.depth + 1, q});
    }
    open_pieces.erase(open_pieces.begin(), open_pieces.begin() + std::ptrdiff_t(split));
    if (split == 0) break;
    round.swap(next);
  }
  for (const Piece& P : open_pieces) undecided_area += P.area;
  out.surface.fraction = area > 0 ? within_area / area : 0;
  out.surface.undecided = area > 0 ? undecided_area / area : 0;
  out.surface.pieces = spent;
  return out;
}

}  // namespace qsphere
