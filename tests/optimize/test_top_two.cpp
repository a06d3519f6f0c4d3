// The incremental owner / runner-up update both optimiser goals share, against a recount of every
// value after each of many random moves (values spread continuously, so no ties; a fifth of them
// at the empty floor, as a subsphere that no longer reaches a direction). Unitless values.
// Thread-safety: each test builds its own values.
#include <gtest/gtest.h>

#include <vector>

#include "geometry/base/counter_rng.hpp"
#include "optimize/top_two.hpp"

using namespace qsphere;
using namespace qsphere::optimize;

TEST(TopTwo, AnUpdateAfterEachMoveEqualsARecountOfAllValues) {
  constexpr std::uint32_t none = 0xffffffffu;
  constexpr double floor = -1.0;
  for (std::size_t n : {1u, 2u, 3u, 7u}) {
    std::vector<double> v(n, floor);
    double h1 = floor, h2 = floor;
    std::uint32_t o1 = none, o2 = none;
    std::size_t recounts = 0;
    for (std::uint64_t step = 0; step < 20000; ++step) {
      const auto k = std::uint32_t(counter_uniform(n, 1, step) * double(n));
      const double h = counter_uniform(n, 2, step) < 0.2 ? floor : counter_uniform(n, 3, step);
      v[k] = h;
      bool recounted = false;
      const bool changed = update_top_two(h, k, h1, o1, h2, o2, floor, none, [&](auto offer) {
        recounted = true;
        for (std::uint32_t j = 0; j < n; ++j)
          if (j != k) offer(v[j], j);
      });
      recounts += recounted;
      double w1 = floor, w2 = floor;
      std::uint32_t p1 = none, p2 = none;
      for (std::uint32_t j = 0; j < n; ++j) offer_top_two(v[j], j, w1, p1, w2, p2);
      ASSERT_EQ(h1, w1) << "n " << n << " step " << step;
      ASSERT_EQ(h2, w2) << "n " << n << " step " << step;
      ASSERT_EQ(o1, p1) << "n " << n << " step " << step;
      ASSERT_EQ(o2, p2) << "n " << n << " step " << step;
      if (!changed) {
        EXPECT_NE(o1, k);
        EXPECT_NE(o2, k);
      }
    }
    if (n > 2) {
      EXPECT_LT(recounts, 20000u / 2) << "most moves update without a recount";
    }
  }
}
