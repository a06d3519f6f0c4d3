// Cube-map cells over a direction set, for cap queries. Unit vectors. Thread-safety: see header.
#include "optimize/direction_cells.hpp"

#include <algorithm>
#include <cmath>
#include <numbers>
#include <utility>

namespace qsphere::optimize {

namespace {
constexpr int kGrid = 32;  // cube-map cells per face side

int cell_of(const Eigen::Vector3d& u) {
  int axis = 0;
  for (int i = 1; i < 3; ++i)
    if (std::abs(u[i]) > std::abs(u[axis])) axis = i;
  const int face = 2 * axis + (u[axis] < 0);
  const double m = std::abs(u[axis]);
  const double a = u[(axis + 1) % 3] / m, b = u[(axis + 2) % 3] / m;
  const int ia = std::clamp(int((a + 1) * 0.5 * kGrid), 0, kGrid - 1);
  const int ib = std::clamp(int((b + 1) * 0.5 * kGrid), 0, kGrid - 1);
  return (face * kGrid + ia) * kGrid + ib;
}
}  // namespace

void DirectionCells::assign(std::vector<Eigen::Vector3d> in) {
  // Stored cell by cell, a cap is a few contiguous index ranges: the per-direction state a
  // query's caller touches is read nearly sequentially, and the lists come out sorted.
  std::vector<std::pair<int, std::uint32_t>> order(in.size());
  for (std::uint32_t i = 0; i < in.size(); ++i) order[i] = {cell_of(in[i]), i};
  std::sort(order.begin(), order.end());
  dir_.resize(in.size());
  cells_.assign(6 * kGrid * kGrid, Cell{});
  for (std::uint32_t u = 0; u < in.size(); ++u) {
    dir_[u] = in[order[u].second];
    Cell& c = cells_[order[u].first];
    if (c.end == 0) c.begin = u;
    c.end = u + 1;
  }
  cell_radius_ = 0;
  for (auto& c : cells_) {
    Eigen::Vector3d m = Eigen::Vector3d::Zero();
    for (auto u = c.begin; u < c.end; ++u) m += dir_[u];
    c.centre = m.norm() > 0 ? Eigen::Vector3d(m.normalized()) : Eigen::Vector3d::UnitZ();
    double cr = 1.0;
    for (auto u = c.begin; u < c.end; ++u) cr = std::min(cr, c.centre.dot(dir_[u]));
    c.radius = std::acos(std::clamp(cr, -1.0, 1.0)) + 1e-12;
    cell_radius_ = std::max(cell_radius_, c.radius);
  }
}

void DirectionCells::cap(const Eigen::Vector3d& axis, double g, std::vector<std::uint32_t>& out) const {
  out.clear();
  const double cg = g >= std::numbers::pi ? -2.0 : std::cos(g);
  // A cell can hold cap directions only if its centre is within g + (largest cell radius); a
  // cell whose whole disc lies inside the cap is taken without testing its directions.
  const double reach = g + cell_radius_;
  const double c_reach = reach >= std::numbers::pi ? -2.0 : std::cos(reach);
  for (const Cell& c : cells_) {
    if (c.begin == c.end) continue;
    const double d = c.centre.dot(axis);
    if (d < c_reach) continue;
    if (g - c.radius > 0 && d >= std::cos(g - c.radius) + 1e-12) {
      for (auto u = c.begin; u < c.end; ++u) out.push_back(u);
      continue;
    }
    for (auto u = c.begin; u < c.end; ++u)
      if (dir_[u].dot(axis) >= cg) out.push_back(u);
  }
}

}  // namespace qsphere::optimize
