// Grids on the unit sphere: counts, unit length, equal-area property, valid triangulations.
#include <gtest/gtest.h>

#include <Eigen/Geometry>
#include <map>

#include "geometry/model/sphere_grid.hpp"
#include "geometry/mesh/sphere_hull.hpp"

using namespace qsphere;

namespace {
// A closed, consistently outward-oriented triangulation of unit vectors: every directed edge once,
// its reverse once, Euler characteristic 2, normals pointing away from O.
void expect_valid_triangulation(const SphereGrid& g) {
  std::map<std::pair<int, int>, int> directed;
  for (const auto& t : g.triangles) {
    const Eigen::Vector3d a = g.nodes[t[0]], b = g.nodes[t[1]], c = g.nodes[t[2]];
    EXPECT_GT((b - a).cross(c - a).dot(a + b + c), 0.0) << "outward orientation";
    for (int e = 0; e < 3; ++e) directed[{t[e], t[(e + 1) % 3]}]++;
  }
  for (const auto& [e, n] : directed) {
    EXPECT_EQ(n, 1);
    EXPECT_EQ(directed.count({e.second, e.first}), 1u) << "edge has a twin";
  }
  const long V = g.nodes.size(), E = directed.size() / 2, F = g.triangles.size();
  EXPECT_EQ(V - E + F, 2);
  EXPECT_EQ(F, 2 * V - 4);
}
}  // namespace

TEST(SphereGrid, FibonacciNodesAreUnitAndEqualArea) {
  const std::size_t n = 20000;
  const auto nodes = fibonacci_nodes(n);
  ASSERT_EQ(nodes.size(), n);
  for (const auto& v : nodes) EXPECT_NEAR(v.norm(), 1.0, 4e-16);  // sqrt/cos/sin: ≤ 2 ulps
  // Equal area: a cap of solid angle 2π(1 − cos β) holds n(1 − cos β)/2 nodes; the lattice's
  // discrepancy for caps is O(√n), so allow 3√n nodes.
  for (const Eigen::Vector3d& axis : {Eigen::Vector3d(1, 0, 0), Eigen::Vector3d(0.3, -0.5, 0.8).normalized()})
    for (double beta : {0.2, 0.7, 1.5}) {
      std::size_t inside = 0;
      for (const auto& v : nodes) inside += v.dot(axis) > std::cos(beta);
      EXPECT_NEAR(double(inside), n * (1 - std::cos(beta)) / 2, 3 * std::sqrt(double(n)));
    }
}

TEST(SphereGrid, IcosphereLevelsHaveTheRightCounts) {
  for (int level = 0; level <= 4; ++level) {
    const SphereGrid g = icosphere(level);
    const std::size_t v = 10 * (std::size_t(1) << (2 * level)) + 2;
    EXPECT_EQ(g.nodes.size(), v);
    EXPECT_EQ(g.triangles.size(), 20 * (std::size_t(1) << (2 * level)));
    EXPECT_EQ(icosphere_level_for(v), level);
    for (const auto& n : g.nodes) EXPECT_NEAR(n.norm(), 1.0, 4e-16);
    expect_valid_triangulation(g);
  }
  EXPECT_EQ(icosphere_level_for(300), -1);
}

TEST(SphereGrid, FibonacciTriangulationIsClosedAndOutward) {
  for (std::size_t n : {4, 40, 300, 5000}) expect_valid_triangulation(triangulate_sphere_nodes(fibonacci_nodes(n)));
}

TEST(SphereGrid, TriangulationKeepsNodeOrder) {
  const auto nodes = fibonacci_nodes(100);
  const SphereGrid g = triangulate_sphere_nodes(nodes);
  EXPECT_EQ(g.nodes, nodes);
}
