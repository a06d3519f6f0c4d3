// The study plan and its runner: dependencies from outputs to inputs, deferred arguments,
// concurrency on k slots, fingerprint skipping, and failure handling. Steps run /bin/sh.
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <sstream>

#include "geometry/base/error.hpp"
#include "test_support.hpp"
#include "tools/study/study_plan.hpp"

namespace fs = std::filesystem;
using qsphere::cli::PlanStep;
using qsphere::cli::run_plan;
using qsphere::cli::StudyPlan;

using qsphere::test::slurp;

namespace {

class Plan : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = fs::temp_directory_path() / ("qsphere_plan_" + std::string(::testing::UnitTest::GetInstance()->current_test_info()->name()));
    fs::remove_all(dir_);
    fs::create_directories(dir_);
  }
  void TearDown() override { fs::remove_all(dir_); }

  // A shell step writing `outputs` (its script does the writing).
  PlanStep sh(const std::string& name, const std::string& script, std::vector<fs::path> inputs, std::vector<fs::path> outputs) {
    PlanStep s;
    s.name = name;
    s.program = "/bin/sh";
    s.command = [script] { return std::vector<std::string>{"-c", script}; };
    s.inputs = std::move(inputs);
    s.outputs = std::move(outputs);
    return s;
  }
  fs::path dir_;
};

}  // namespace

TEST_F(Plan, DependenciesFollowFromOutputsToInputs) {
  StudyPlan p;
  const fs::path a = dir_ / "a", b = dir_ / "b", c = dir_ / "c";
  p.add(sh("make-a", "true", {}, {a}));
  p.add(sh("make-b", "true", {a, dir_ / "outside"}, {b}));
  p.add(sh("make-c", "true", {b, a}, {c}));
  const auto d = p.dependencies();
  EXPECT_TRUE(d[0].empty());
  EXPECT_EQ(d[1], std::vector<std::size_t>{0});  // a file from outside the plan adds none
  EXPECT_EQ(d[2], (std::vector<std::size_t>{0, 1}));
  // Two writers of one file, or a step reading what a later step writes, are plan errors.
  EXPECT_THROW(p.add(sh("again-a", "true", {}, {a})), std::logic_error);
  StudyPlan q;
  q.add(sh("reads-later", "true", {b}, {c}));
  q.add(sh("writes-b", "true", {}, {b}));
  EXPECT_THROW(q.dependencies(), std::logic_error);
}

TEST_F(Plan, ArgumentsAreComputedWhenTheStepBecomesReady) {
  StudyPlan p;
  const fs::path n = dir_ / "n.txt", twice = dir_ / "twice.txt";
  p.add(sh("write-n", "echo 21 > '" + n.string() + "'", {}, {n}));
  PlanStep s;
  s.name = "use-n";
  s.program = "/bin/sh";
  s.inputs = {n};
  s.outputs = {twice};
  // Reads the earlier step's output: it exists only once that step is done.
  s.command = [n, twice] {
    const int v = std::stoi(slurp(n));
    return std::vector<std::string>{"-c", "echo " + std::to_string(2 * v) + " > '" + twice.string() + "'"};
  };
  p.add(std::move(s));
  run_plan(p, {dir_ / "study", 1, 2});
  EXPECT_EQ(slurp(twice), "42\n");
}

TEST_F(Plan, TwoSlotsRunTwoStepsAtOnce) {
  // Each step waits (up to 20 s) for the other's marker: with one slot neither could finish,
  // with two both do. No timing is asserted; the waits only bound a failure.
  const fs::path ma = dir_ / "a.started", mb = dir_ / "b.started", oa = dir_ / "a.out", ob = dir_ / "b.out";
  auto waiting = [](const fs::path& mine, const fs::path& other, const fs::path& out) {
    return "touch '" + mine.string() + "'; i=0; while [ ! -e '" + other.string() +
           "' ]; do i=$((i+1)); [ $i -gt 200 ] && exit 3; sleep 0.1; done; touch '" + out.string() + "'";
  };
  StudyPlan p;
  p.add(sh("a", waiting(ma, mb, oa), {}, {oa}));
  p.add(sh("b", waiting(mb, ma, ob), {}, {ob}));
  run_plan(p, {dir_ / "study", 2, 2});
  EXPECT_TRUE(fs::exists(oa));
  EXPECT_TRUE(fs::exists(ob));
}

TEST_F(Plan, UnchangedStepsAreSkippedAndAChangedInputRerunsItsDependents) {
  const fs::path in = dir_ / "in.txt", mid = dir_ / "mid.txt", end = dir_ / "end.txt", side = dir_ / "side.txt";
  const fs::path log = dir_ / "log.txt";
  std::ofstream(in) << "one";
  auto plan = [&] {
    StudyPlan p;
    p.add(sh("mid", "cat '" + in.string() + "' > '" + mid.string() + "'; echo mid >> '" + log.string() + "'", {in}, {mid}));
    p.add(sh("end", "cat '" + mid.string() + "' > '" + end.string() + "'; echo end >> '" + log.string() + "'", {mid}, {end}));
    p.add(sh("side", "echo side > '" + side.string() + "'; echo side >> '" + log.string() + "'", {}, {side}));
    return p;
  };
  run_plan(plan(), {dir_ / "study", 1, 1});
  EXPECT_EQ(slurp(log), "mid\nend\nside\n") << "one slot: plan order";
  run_plan(plan(), {dir_ / "study", 1, 1});
  EXPECT_EQ(slurp(log), "mid\nend\nside\n") << "nothing reruns";
  std::ofstream(in) << "two";
  run_plan(plan(), {dir_ / "study", 1, 1});
  EXPECT_EQ(slurp(log), "mid\nend\nside\nmid\nend\n") << "the changed input reruns its step and what depends on it";
  EXPECT_EQ(slurp(end), "two");
  fs::remove(side);
  run_plan(plan(), {dir_ / "study", 1, 1});
  EXPECT_EQ(slurp(log), "mid\nend\nside\nmid\nend\nside\n") << "a missing output reruns its step";
}

TEST_F(Plan, AFailedStepStopsTheRunWithItsExitCodeAndLeavesNoManifest) {
  const fs::path ok = dir_ / "ok.txt", bad = dir_ / "bad.txt", after = dir_ / "after.txt";
  StudyPlan p;
  p.add(sh("ok", "touch '" + ok.string() + "'", {}, {ok}));
  p.add(sh("bad", "echo 'bad step says why' >&2; exit 2", {ok}, {bad}));
  p.add(sh("after", "touch '" + after.string() + "'", {bad}, {after}));
  try {
    run_plan(p, {dir_ / "study", 1, 2});
    FAIL() << "the failing step was not reported";
  } catch (const qsphere::StepError& e) {
    EXPECT_EQ(e.exit_code(), 2);
    EXPECT_NE(std::string(e.what()).find("bad"), std::string::npos) << e.what();
  }
  EXPECT_TRUE(fs::exists(dir_ / "study/.steps/ok.json"));
  EXPECT_FALSE(fs::exists(dir_ / "study/.steps/bad.json"));
  EXPECT_FALSE(fs::exists(after)) << "a step after a failed one never starts";
}

TEST_F(Plan, InProcessStepsWriteTheirOutputsAtomically) {
  const fs::path a = dir_ / "a.txt", b = dir_ / "b.txt";
  StudyPlan p;
  PlanStep s;
  s.name = "local";
  s.outputs = {a, b};
  s.params = "v1";
  s.make = [&] { return std::map<fs::path, std::string>{{a, "alpha"}, {b, "beta"}}; };
  p.add(std::move(s));
  run_plan(p, {dir_ / "study", 1, 1});
  EXPECT_EQ(slurp(a), "alpha");
  EXPECT_EQ(slurp(b), "beta");
  for (const auto& f : fs::directory_iterator(dir_))
    EXPECT_EQ(f.path().filename().string().find(".tmp"), std::string::npos) << f.path();
}
