// A set of unit directions stored cell by cell (a 32×32 cube map per face), so that the
// directions inside a cap are found by testing cells, not every direction, and come out in
// ascending index order. Frame: the particle's, unit vectors. Thread-safety: value type; const
// queries are safe to share.
#pragma once

#include <Eigen/Core>
#include <cstdint>
#include <vector>

namespace qsphere::optimize {

class DirectionCells {
 public:
  /// Takes `dirs` (unit vectors) and sorts them by cell: index u of the result is not the input's.
  void assign(std::vector<Eigen::Vector3d> dirs);
  std::size_t size() const { return dir_.size(); }
  const Eigen::Vector3d& operator[](std::size_t u) const { return dir_[u]; }
  const std::vector<Eigen::Vector3d>& directions() const { return dir_; }
  /// Indices, ascending, of the directions u with dir[u]·axis ≥ cos g (half-angle g in radians,
  /// g ≥ π: all of them; axis a unit vector). `out` is cleared first.
  void cap(const Eigen::Vector3d& axis, double g, std::vector<std::uint32_t>& out) const;

 private:
  struct Cell {
    Eigen::Vector3d centre = Eigen::Vector3d::UnitZ();
    double radius = 0;                 // angular radius of the cell's directions about centre
    std::uint32_t begin = 0, end = 0;  // its directions are dir_[begin, end)
  };
  std::vector<Eigen::Vector3d> dir_;
  std::vector<Cell> cells_;
  double cell_radius_ = 0;  // largest angular radius of a cell
};

}  // namespace qsphere::optimize
