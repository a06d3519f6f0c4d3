// DirectionCells' cap queries against a scan of every direction, over caps from a point to the
// whole sphere, axes on cell corners and edges, and direction sets from 1 to 10⁵. Unit vectors.
// Thread-safety: each test builds its own values.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <numbers>
#include <vector>

#include "optimize/direction_cells.hpp"
#include "test_support.hpp"

using namespace qsphere;
using optimize::DirectionCells;

namespace {

std::vector<Eigen::Vector3d> random_dirs(std::uint64_t seed, std::size_t n) {
  std::vector<Eigen::Vector3d> d(n);
  for (std::size_t i = 0; i < n; ++i) d[i] = test::random_direction(seed, i);
  return d;
}

// The cap by a scan, with the query's own comparison (dot ≥ cos g; g ≥ π: everything). Cells
// whose whole disc lies in the cap are taken untested with a 1e-12 margin on their angular
// radius, so a direction within ~1e-12 of the cap's rim may be in one and not the other: those
// are reported as `rim` and excused.
void compare(const DirectionCells& c, const Eigen::Vector3d& axis, double g) {
  std::vector<std::uint32_t> got;
  c.cap(axis, g, got);
  ASSERT_TRUE(std::is_sorted(got.begin(), got.end())) << "ascending index order";
  ASSERT_TRUE(std::adjacent_find(got.begin(), got.end()) == got.end()) << "no index twice";
  const double cg = g >= std::numbers::pi ? -2.0 : std::cos(g);
  std::size_t k = 0;
  for (std::uint32_t u = 0; u < c.size(); ++u) {
    const double d = c[u].dot(axis);
    const bool want = d >= cg, rim = std::abs(d - cg) < 1e-9;
    const bool have = k < got.size() && got[k] == u;
    if (have) ++k;
    if (!rim) {
      EXPECT_EQ(have, want) << "direction " << u << " dot " << d << " cos g " << cg << " g " << g;
    }
  }
  EXPECT_EQ(k, got.size()) << "indices beyond the set";
}

}  // namespace

TEST(DirectionCells, AssignKeepsTheSameDirectionsInCellOrder) {
  const auto dirs = random_dirs(3, 5000);
  DirectionCells c;
  c.assign(dirs);
  ASSERT_EQ(c.size(), dirs.size());
  auto key = [](const Eigen::Vector3d& v) { return std::array<double, 3>{v.x(), v.y(), v.z()}; };
  std::vector<std::array<double, 3>> a, b;
  for (const auto& v : dirs) a.push_back(key(v));
  for (const auto& v : c.directions()) b.push_back(key(v));
  std::sort(a.begin(), a.end());
  std::sort(b.begin(), b.end());
  EXPECT_EQ(a, b) << "a permutation of the input, bit for bit";
}

TEST(DirectionCells, CapsMatchAScanOfEveryDirection) {
  DirectionCells c;
  c.assign(random_dirs(11, 20000));
  const std::vector<double> gs{0.0, 1e-9, 1e-4, 0.02, 0.3, 1.0, std::numbers::pi / 2, 2.2, 3.1, std::numbers::pi - 1e-9,
                               std::numbers::pi, 5.0};
  std::vector<Eigen::Vector3d> axes;
  for (std::uint64_t i = 0; i < 12; ++i) axes.push_back(test::random_direction(12, i));
  // Cube-map corners, edges and face centres (where cells meet), and a stored direction itself.
  axes.push_back(Eigen::Vector3d(1, 1, 1).normalized());
  axes.push_back(Eigen::Vector3d(1, -1, 0).normalized());
  axes.push_back(Eigen::Vector3d::UnitZ());
  axes.push_back(-Eigen::Vector3d::UnitX());
  axes.push_back(c[1234]);
  for (const auto& a : axes)
    for (double g : gs) compare(c, a, g);
}

TEST(DirectionCells, OneDirectionAndAHundredThousand) {
  DirectionCells one;
  one.assign({Eigen::Vector3d(0, 0.6, 0.8)});
  for (double g : {0.0, 0.5, 3.0, 4.0}) compare(one, Eigen::Vector3d(0, 0, 1), g);
  DirectionCells many;
  many.assign(random_dirs(5, 100000));
  for (double g : {1e-3, 0.1, 1.5}) compare(many, test::random_direction(6, 0), g);
  std::vector<std::uint32_t> all;
  many.cap(Eigen::Vector3d::UnitY(), std::numbers::pi, all);
  EXPECT_EQ(all.size(), many.size()) << "g = π holds every direction";
}
