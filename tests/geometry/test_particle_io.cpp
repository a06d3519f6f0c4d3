// Particle file format: exact round trip and one clear error per broken rule.
#include <gtest/gtest.h>

#include <cstring>
#include <string>

#include "geometry/base/error.hpp"
#include "geometry/model/particle_io.hpp"
#include "test_support.hpp"

using namespace qsphere;

namespace {
std::string data(const std::string& name) { return std::string(QSPHERE_DATA_DIR) + "/invalid/" + name; }

void expect_rejected(const std::string& file, const std::string& entry, const std::string& rule_part) {
  try {
    read_particle(data(file));
    ADD_FAILURE() << file << " was accepted";
  } catch (const InputError& e) {
    EXPECT_EQ(e.source(), data(file));
    EXPECT_EQ(e.entry(), entry) << e.what();
    EXPECT_NE(e.rule().find(rule_part), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find(file), std::string::npos) << "message names the file";
  }
}
}  // namespace

TEST(ParticleIo, RoundTripIsBitExact) {
  ParticleFile f;
  f.particle = test::random_particle(3, 500, 1e-9, 0.5);
  f.meta = {{"generator", "test"}, {"seed", 3}, {"x", 0.1}};
  const ParticleFile g = parse_particle(particle_to_json(f), "mem");
  ASSERT_EQ(g.particle.spheres.size(), f.particle.spheres.size());
  for (std::size_t k = 0; k < f.particle.spheres.size(); ++k) {
    EXPECT_EQ(0, std::memcmp(f.particle.spheres[k].centre.data(), g.particle.spheres[k].centre.data(), 24));
    EXPECT_EQ(f.particle.spheres[k].radius, g.particle.spheres[k].radius);
  }
  EXPECT_EQ(g.meta, f.meta);
  EXPECT_EQ(particle_to_json(g), particle_to_json(f)) << "serialisation is a fixed point";
}

TEST(ParticleIo, FileShapeIsTheDocumentedOne) {
  ParticleFile f;
  f.particle = test::make_particle({{0.1, 0.2, 0.3, 0.4}});
  const auto j = nlohmann::json::parse(particle_to_json(f));
  EXPECT_EQ(j["format"], "qsphere-particle/1");
  EXPECT_EQ(j["enveloping_radius"], 1.0);
  EXPECT_EQ(j["spheres"][0][3], 0.4);
  EXPECT_TRUE(j["meta"].is_object());
  EXPECT_NE(particle_to_json(f).find("0.10000000000000001"), std::string::npos) << "17 digits";
}

TEST(ParticleIo, EveryBrokenRuleIsNamed) {
  expect_rejected("malformed.json", "", "malformed JSON");
  expect_rejected("wrong_format.json", "format", "wrong format tag");
  expect_rejected("missing_format.json", "format", "missing format tag");
  expect_rejected("empty_spheres.json", "spheres", "empty");
  expect_rejected("nonfinite.json", "", "malformed JSON");  // 1e999 overflows in the parser
  expect_rejected("negative_radius.json", "spheres[2]", "radius must be > 0");
  expect_rejected("zero_radius.json", "spheres[0]", "radius must be > 0");
  expect_rejected("outside_envelope.json", "spheres[1]", "outside the enveloping sphere");
  expect_rejected("unknown_key.json", "colour", "unknown key");
  expect_rejected("short_entry.json", "spheres[0]", "4 numbers");
}

TEST(ParticleIo, NonFiniteValuesAreRejectedByValidation) {
  Particle p = test::make_particle({{0, 0, 0, 0.5}, {0, 0, 0, 0.5}});
  p.spheres[1].centre.y() = INFINITY;
  EXPECT_THROW(validate_particle(p, "mem"), InputError);
  p.spheres[1].centre.y() = 0;
  p.spheres[1].radius = NAN;
  try {
    validate_particle(p, "mem");
    FAIL();
  } catch (const InputError& e) {
    EXPECT_EQ(e.entry(), "spheres[1]");
  }
}

TEST(ParticleIo, ScalesOutsideDoubleRangeAreRejected) {
  // The kernels square lengths: R beyond [1e-30, 1e15] or r < 1e-15 R cannot be resolved.
  for (double R : {1e-31, 1e16}) {
    try {
      validate_particle(test::make_particle({{0, 0, 0, 0.5 * R}}, R), "mem");
      ADD_FAILURE() << R;
    } catch (const InputError& e) {
      EXPECT_EQ(e.entry(), "enveloping_radius");
    }
  }
  try {
    validate_particle(test::make_particle({{0, 0, 0, 0.5}, {0.5, 0, 0, 1e-16}}), "mem");
    ADD_FAILURE();
  } catch (const InputError& e) {
    EXPECT_EQ(e.entry(), "spheres[1]");
  }
  EXPECT_NO_THROW(validate_particle(test::make_particle({{0, 0, 0, 0.5e15}}, 1e15), "mem"));
}

TEST(ParticleIo, EnvelopeToleranceIsOneEMinusTwelveR) {
  for (double R : {1.0, 1e-3, 1e4}) {
    Particle ok = test::make_particle({{0.5 * R, 0, 0, 0.5 * R * (1 + 5e-13)}}, R);
    EXPECT_NO_THROW(validate_particle(ok, "mem")) << R;
    Particle bad = test::make_particle({{0.5 * R, 0, 0, 0.5 * R * (1 + 4e-12)}}, R);
    EXPECT_THROW(validate_particle(bad, "mem"), InputError) << R;
  }
}
