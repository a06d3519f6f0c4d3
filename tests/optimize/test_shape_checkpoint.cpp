// The checkpoint file of an interrupted optimisation: the round trip keeps every bit of the
// state, each broken rule is refused naming its key, and another run's checkpoint is refused
// with the reason. Optimiser units (R = 1). Thread-safety: pure functions on values.
#include <gtest/gtest.h>

#include <limits>
#include <nlohmann/json.hpp>

#include "geometry/base/error.hpp"
#include "optimize/shape_checkpoint.hpp"

using namespace qsphere;
using namespace qsphere::optimize;

namespace {

CheckpointFile sample() {
  CheckpointFile f;
  f.identity.parameters = {{"reference", "ref.json"}, {"n", 40}, {"match", "depth"}};
  f.identity.seed = 7;
  f.identity.version = "1.2.3";
  f.checkpoint.run_seed = 7000021;
  HroState& s = f.checkpoint.state;
  // Values whose shortest decimal forms need all 17 digits, a subnormal and a negative zero.
  s.x = {0.1, 1.0 / 3.0, std::numeric_limits<double>::denorm_min(), -0.0, 0.7071067811865476};
  s.sigma = {1e-300, 2.5, 0.125, 1e-3, std::nextafter(1.0, 2.0)};
  s.goal = 0.018154321987654321;
  s.evals = 123456789012ull;
  s.accepted = 2136;
  s.last_improvement = 9000;
  s.seconds = 10.234;
  s.refresh_progress = 0.5;
  s.rng_state = "00ff7a";
  return f;
}

// The message of parsing `text`, "" when it parses.
std::string refusal(const std::string& text) {
  try {
    parse_checkpoint(text, "ck.json");
  } catch (const InputError& e) {
    return e.what();
  }
  return "";
}

std::string edited(void (*edit)(nlohmann::json&)) {
  nlohmann::json j = nlohmann::json::parse(checkpoint_json(sample()));
  edit(j);
  return j.dump();
}

}  // namespace

TEST(ShapeCheckpoint, TheRoundTripKeepsEveryBit) {
  const CheckpointFile f = sample();
  const CheckpointFile g = parse_checkpoint(checkpoint_json(f), "ck.json");
  const HroState &a = f.checkpoint.state, &b = g.checkpoint.state;
  ASSERT_EQ(a.x.size(), b.x.size());
  for (std::size_t i = 0; i < a.x.size(); ++i) {
    EXPECT_EQ(std::signbit(a.x[i]), std::signbit(b.x[i])) << i;
    EXPECT_EQ(a.x[i], b.x[i]) << i;
    EXPECT_EQ(a.sigma[i], b.sigma[i]) << i;
  }
  EXPECT_EQ(a.goal, b.goal);
  EXPECT_EQ(a.evals, b.evals);
  EXPECT_EQ(a.accepted, b.accepted);
  EXPECT_EQ(a.last_improvement, b.last_improvement);
  EXPECT_EQ(a.seconds, b.seconds);
  EXPECT_EQ(a.refresh_progress, b.refresh_progress);
  EXPECT_EQ(a.rng_state, b.rng_state);
  EXPECT_EQ(g.checkpoint.run_seed, f.checkpoint.run_seed);
  EXPECT_EQ(g.identity.seed, f.identity.seed);
  EXPECT_EQ(g.identity.version, f.identity.version);
  EXPECT_EQ(g.identity.parameters, f.identity.parameters);
  EXPECT_EQ(checkpoint_json(g), checkpoint_json(f)) << "the text is a fixed point";
}

TEST(ShapeCheckpoint, EachBrokenRuleIsRefusedNamingItsKey) {
  EXPECT_EQ(refusal(checkpoint_json(sample())), "");
  EXPECT_NE(refusal("{\"format\": ").find("ck.json: malformed checkpoint"), std::string::npos);
  EXPECT_EQ(refusal("[1]"), "ck.json: a checkpoint is a JSON object");
  EXPECT_NE(refusal(edited([](nlohmann::json& j) { j["format"] = "qsphere-checkpoint/1"; })).find("ck.json: format: written by an earlier qsphere"),
            std::string::npos);
  EXPECT_NE(refusal(edited([](nlohmann::json& j) { j["format"] = "qsphere-checkpoint/9"; })).find("ck.json: format: must be"),
            std::string::npos);
  EXPECT_EQ(refusal(edited([](nlohmann::json& j) { j["colour"] = 1; })), "ck.json: colour: not a key of a checkpoint");
  EXPECT_EQ(refusal(edited([](nlohmann::json& j) { j["state"]["colour"] = 1; })), "ck.json: state.colour: not a key of a checkpoint");
  EXPECT_EQ(refusal(edited([](nlohmann::json& j) { j.erase("run_seed"); })), "ck.json: run_seed: missing");
  EXPECT_EQ(refusal(edited([](nlohmann::json& j) { j["seed"] = -1; })), "ck.json: seed: must be an integer >= 0");
  EXPECT_EQ(refusal(edited([](nlohmann::json& j) { j["parameters"] = 3; })), "ck.json: parameters: must be an object");
  EXPECT_EQ(refusal(edited([](nlohmann::json& j) { j["state"]["sigma"].erase(0); })),
            "ck.json: state.sigma: must have as many entries as state.x");
  EXPECT_EQ(refusal(edited([](nlohmann::json& j) { j["state"]["accepted"] = j["state"]["evals"].get<std::uint64_t>() + 1; })),
            "ck.json: state.accepted: exceeds state.evals");
  EXPECT_EQ(refusal(edited([](nlohmann::json& j) { j["state"]["last_improvement"] = j["state"]["evals"].get<std::uint64_t>() + 1; })),
            "ck.json: state.last_improvement: exceeds state.evals");
  EXPECT_EQ(refusal(edited([](nlohmann::json& j) { j["state"]["seconds"] = -1.0; })), "ck.json: state.seconds: must be >= 0");
  EXPECT_EQ(refusal(edited([](nlohmann::json& j) { j["state"]["refresh_progress"] = 1.5; })),
            "ck.json: state.refresh_progress: must be in [0, 1]");
  for (const char* bad : {"", "abc", "00FF", "0g"}) {
    nlohmann::json j = nlohmann::json::parse(checkpoint_json(sample()));
    j["state"]["rng_state"] = bad;
    EXPECT_EQ(refusal(j.dump()), "ck.json: state.rng_state: must be an even number of lowercase hex digits") << bad;
  }
}

TEST(ShapeCheckpoint, AnotherRunsCheckpointIsRefusedWithTheReason) {
  const CheckpointFile saved = sample();
  auto reason = [&](void (*edit)(CheckpointIdentity&)) {
    CheckpointIdentity now = saved.identity;
    edit(now);
    try {
      require_same_run(saved, now, "ck.json");
    } catch (const InputError& e) {
      return std::string(e.what());
    }
    return std::string();
  };
  EXPECT_EQ(reason([](CheckpointIdentity&) {}), "") << "the same run resumes";
  EXPECT_EQ(reason([](CheckpointIdentity& i) { i.version = "1.2.4"; }),
            "ck.json: version: written by another run: qsphere 1.2.3, this is 1.2.4");
  EXPECT_EQ(reason([](CheckpointIdentity& i) { i.parameters["reference"] = "other.json"; }),
            "ck.json: parameters.reference: written by another run: another reference particle");
  EXPECT_EQ(reason([](CheckpointIdentity& i) { i.parameters["match"] = "both"; }),
            "ck.json: parameters.match: written by another run: another goal (match)");
  EXPECT_EQ(reason([](CheckpointIdentity& i) { i.parameters["scene"] = "paper.toml"; }),
            "ck.json: parameters.scene: written by another run: another goal (scene)");
  EXPECT_EQ(reason([](CheckpointIdentity& i) { i.parameters["n"] = 80, i.parameters["rays"] = 5000; }),
            "ck.json: parameters: written by another run: other options (n, rays)");
  EXPECT_EQ(reason([](CheckpointIdentity& i) { i.seed = 8; }), "ck.json: seed: written by another run: seed 7, this run has 8");
}
