// The renderer against the image computed here by hand: an orthographic view of one ball, the
// pixel centres' rays, Lambert shading with the renderer's stated light and base colour. Lengths
// normalised by R; image row 0 at the top.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstdlib>
#include <numbers>
#include <string>

#include "geometry/base/error.hpp"
#include "geometry/export/render.hpp"
#include "test_support.hpp"

namespace {

// One ball (centre (cx, 0, 0), radius r; R = 1) seen from +z at one ray per pixel: right = x,
// up = y, the frame spans ±1.08 R. A pixel whose centre's ray misses is white; one that hits
// has base (0.62, 0.70, 0.82) × (0.25 + 0.75 max(0, n·light)), light ∝ 0.6 x + 0.7 y + 0.4 z.
// The renderer casts in float (origins, normals): ±1 level, and the pixels within 1e-5 of the
// silhouette (float rounding of the origin decides them) are skipped.
void expect_one_ball_image(double cx, double r) {
  const int size = 64;
  qsphere::RenderOptions o;
  o.size = size;
  o.view = Eigen::Vector3d::UnitZ();
  o.supersample = 1;
  const qsphere::Image img = qsphere::render_particle(qsphere::test::make_particle({{cx, 0, 0, r}}), o);
  ASSERT_EQ(img.width, size);
  ASSERT_EQ(img.height, size);
  ASSERT_EQ(img.rgb.size(), std::size_t(size) * size * 3);
  const Eigen::Vector3d light = Eigen::Vector3d(0.6, 0.7, 0.4).normalized(), base(0.62, 0.70, 0.82);
  int hits = 0, checked = 0;
  for (int row = 0; row < size; ++row)
    for (int col = 0; col < size; ++col) {
      const double x = ((col + 0.5) / size * 2 - 1) * 1.08, y = (1 - (row + 0.5) / size * 2) * 1.08;
      const double q = ((x - cx) * (x - cx) + y * y) / (r * r);
      if (std::abs(q - 1) < 1e-5) continue;
      Eigen::Vector3d want(1, 1, 1);
      if (q < 1) {
        ++hits;
        const Eigen::Vector3d n((x - cx) / r, y / r, std::sqrt(1 - q));
        want = base * (0.25 + 0.75 * std::max(0.0, n.dot(light)));
      }
      for (int c = 0; c < 3; ++c) {
        const int got = img.rgb[(std::size_t(row) * size + col) * 3 + c];
        const long expect = std::lround(255 * std::clamp(want[c], 0.0, 1.0));
        ASSERT_LE(std::abs(got - int(expect)), 1) << "row " << row << " col " << col << " channel " << c;
      }
      ++checked;
    }
  // The disc covers π r² / (2.16)² of the frame: the image is not blank or full. ±0.02: the
  // ~190 pixels the silhouette crosses (of 4096) can move the count by at most 0.046, and their
  // centres fall in or out evenly, so the fraction is within 1/4096·√190 ≈ 0.003 typically.
  EXPECT_NEAR(double(hits) / (size * size), std::numbers::pi * r * r / (2.16 * 2.16), 0.02);
  EXPECT_GT(checked, size * size * 9 / 10);
}

}  // namespace

TEST(Render, OneBallIsItsOrthographicLambertImage) {
  expect_one_ball_image(0.0, 1.0);
  expect_one_ball_image(0.5, 0.5);  // off centre: the frame is the enveloping sphere's, not the ball's
}

TEST(Render, PngCarriesTheImageSize) {
  qsphere::RenderOptions o;
  o.size = 32;
  const std::string png = qsphere::png_bytes(qsphere::render_particle(qsphere::test::make_particle({{0, 0, 0, 1}}), o));
  ASSERT_GT(png.size(), 33u);
  EXPECT_EQ(png.substr(0, 8), std::string("\x89PNG\r\n\x1a\n", 8));
  EXPECT_EQ(png.substr(12, 4), "IHDR");
  auto be32 = [&](std::size_t at) {
    return (unsigned(std::uint8_t(png[at])) << 24) | (unsigned(std::uint8_t(png[at + 1])) << 16) |
           (unsigned(std::uint8_t(png[at + 2])) << 8) | unsigned(std::uint8_t(png[at + 3]));
  };
  EXPECT_EQ(be32(16), 32u);  // width
  EXPECT_EQ(be32(20), 32u);  // height
}

TEST(InvalidInput, RenderRefusesMeaninglessOptions) {
  const qsphere::Particle p = qsphere::test::make_particle({{0, 0, 0, 1}});
  auto refused = [&](auto edit) {
    qsphere::RenderOptions o;
    o.size = 32;
    edit(o);
    EXPECT_THROW(qsphere::render_particle(p, o), qsphere::InputError);
  };
  refused([](qsphere::RenderOptions& o) { o.size = 8; });
  refused([](qsphere::RenderOptions& o) { o.size = 9000; });
  refused([](qsphere::RenderOptions& o) { o.view = Eigen::Vector3d::Zero(); });
  refused([](qsphere::RenderOptions& o) { o.supersample = 0; });
  refused([](qsphere::RenderOptions& o) { o.supersample = 9; });
}
