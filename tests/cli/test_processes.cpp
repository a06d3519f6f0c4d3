// The qsphere command as a process: SIGTERM and SIGKILL at any moment (checkpoints, the best
// particle so far, a study's steps dying with their runner), waits by progress (CPU time used,
// files written), never by the clock. Runs the built binary in a scratch directory.
#include "cli_fixture.hpp"

TEST_F(Cli, OptimizeCheckpointSurvivesSigtermAndResumes) {
  ASSERT_EQ(run("generate regular --seed 1 -o ref.json").code, 0);
  // A sign of progress, not a fixed time: half a CPU-second of work (the set-up, or the search
  // under a sanitizer build). A signal at any moment must end it with 130 and a checkpoint.
  terminate_after_cpu("--quiet optimize --reference ref.json --n 40 --seed 2 --rays 20000 --max-seconds 30 --checkpoint ck.json -o out.json", 0.5);
  EXPECT_TRUE(fs::exists(dir_ / "ck.json"));
  const auto ck = nlohmann::json::parse(slurp(dir_ / "ck.json"));
  const std::uint64_t done = ck["state"]["evals"];
  // Stopped in the search: the best particle so far, complete and marked; in the set-up: none.
  if (done > 0) {
    ASSERT_TRUE(fs::exists(dir_ / "out.json")) << "the best particle so far is kept";
    const auto best = nlohmann::json::parse(slurp(dir_ / "out.json"));
    EXPECT_EQ(best["meta"]["interrupted"], true);
    EXPECT_EQ(best["meta"]["evaluations"], done);
    EXPECT_EQ(best["spheres"].size(), 40u);
    EXPECT_DOUBLE_EQ(best["meta"]["goal"].get<double>(), ck["state"]["goal"].get<double>());
  } else {
    EXPECT_FALSE(fs::exists(dir_ / "out.json"));
  }
  fs::copy_file(dir_ / "ck.json", dir_ / "saved.json");
  // Resume with an evaluation budget just above what was done: it continues, then finishes,
  // writes the particle and removes the checkpoint.
  const Outcome r = run("optimize --reference ref.json --n 40 --seed 2 --rays 20000 --max-seconds 30 --checkpoint ck.json "
                        "--max-evals " + std::to_string(done + 100) + " -o out.json");
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_FALSE(fs::exists(dir_ / "ck.json"));
  EXPECT_EQ(qsphere::read_particle((dir_ / "out.json").string()).meta["evaluations"], done + 100);
  // A checkpoint of another run is refused with the reason; nothing is written and the
  // checkpoint is left as it was.
  ASSERT_EQ(run("generate regular --seed 3 -o ref3.json").code, 0);
  const std::string same = "--n 40 --seed 2 --rays 20000 --max-evals 10 --checkpoint other.json -o x.json";
  auto edited = [&](const std::function<void(nlohmann::json&)>& edit) {
    nlohmann::json j = nlohmann::json::parse(slurp(dir_ / "saved.json"));
    edit(j);
    std::ofstream(dir_ / "other.json") << j.dump();
  };
  auto refused = [&](const std::string& args, const std::string& reason) {
    const std::string before = slurp(dir_ / "other.json");
    const Outcome o = run("optimize " + args);
    EXPECT_EQ(o.code, 2) << args;
    EXPECT_NE(o.err.find("other.json"), std::string::npos) << o.err;
    EXPECT_NE(o.err.find(reason), std::string::npos) << o.err;
    EXPECT_FALSE(fs::exists(dir_ / "x.json"));
    EXPECT_EQ(slurp(dir_ / "other.json"), before);
  };
  edited([](nlohmann::json&) {});
  refused("--reference ref3.json " + same, "another reference particle");
  refused("--reference ref.json --match contact --scene " + data("scenes/paper.toml ") + same,
          "another goal (match)");
  refused("--reference ref.json --bins 10 " + same, "other options (bins)");
  refused("--reference ref.json " + std::string("--n 40 --seed 5 --rays 20000 --max-evals 10 --checkpoint other.json -o x.json"),
          "seed 2, this run has 5");
  edited([](nlohmann::json& j) { j["version"] = "0.0.1"; });
  refused("--reference ref.json " + same, "qsphere 0.0.1, this is " + std::string(qsphere::kVersion));
  edited([](nlohmann::json& j) { j["format"] = "qsphere-checkpoint/1"; });
  refused("--reference ref.json " + same, "earlier qsphere");
  edited([](nlohmann::json& j) { j["state"]["sigma"].erase(0); });
  refused("--reference ref.json " + same, "state.sigma: must have as many entries as state.x");
  edited([](nlohmann::json& j) { j["state"]["colour"] = 1; });
  refused("--reference ref.json " + same, "state.colour: not a key of a checkpoint");
}

TEST_F(Cli, KilledStudyTakesItsRunningStepsWithIt) {
  // A study whose optimisations would run 30 s each: its runner is SIGKILLed while they run.
  const std::string cmd = "cd '" + dir_.string() + "' && exec '" QSPHERE_BIN "' --quiet reproduce --optimize-seconds 30 "
                          "--impacts 40 --rays 20000 --no-plots -o study > /dev/null 2>&1";
  const pid_t runner = spawn_shell(cmd);
  ASSERT_GT(runner, 0);
  std::vector<pid_t> steps;
  for (int i = 0; i < 600 && steps.empty(); ++i) {  // a sign of progress, not a fixed wait: up to 60 s
    steps = children_of(runner, "optimize");
    if (steps.empty()) usleep(100000);
  }
  ASSERT_FALSE(steps.empty()) << "no optimisation started";
  kill(runner, SIGKILL);
  waitpid(runner, nullptr, 0);
  // Each running step gets SIGTERM from the kernel and stops within its next evaluations.
  for (pid_t p : steps) {
    bool gone = false;
    for (int i = 0; i < 100 && !gone; ++i) {
      gone = !alive(p);
      if (!gone) usleep(100000);
    }
    EXPECT_TRUE(gone) << "step " << p << " outlived its study";
  }
  EXPECT_FALSE(fs::exists(dir_ / "study/particles/a.json"));
  EXPECT_FALSE(fs::exists(dir_ / "study/particles/d.json"));
}

TEST_F(Cli, OptimizeSigtermDuringItsSetUpEndsCleanlyWithACheckpoint) {
  // The contact goal's set-up (the reference's exact distributions) takes over a second: a
  // SIGTERM a fifth of a CPU-second in lands in it. The search then stops before its first
  // evaluation: exit 130, a checkpoint, no particle.
  const std::string ref = data("particles/reference.json");
  const std::string scene = data("scenes/paper.toml");
  // The contact goal's set-up over 2·10⁶ directions (several CPU-seconds, ~10x the wait: work,
  // not a clock, decides) is where the signal arrives.
  terminate_after_cpu("--quiet --threads 1 optimize --reference " + ref + " --n 40 --match both --scene " + scene +
                          " --contact-directions 2000000 --max-seconds 30 --checkpoint ck.json -o out.json",
                      0.2);
  ASSERT_TRUE(fs::exists(dir_ / "ck.json"));
  EXPECT_EQ(nlohmann::json::parse(slurp(dir_ / "ck.json"))["state"]["evals"], 0u) << "stopped before the search began";
  EXPECT_FALSE(fs::exists(dir_ / "out.json"));
}

TEST_F(Cli, APlanParentVariableOutsideAPlanIsHarmlessUnlessItsRunnerIsGone) {
  const std::string ref = data("particles/reference.json");
  // A live process that is not the command's parent (this test, whose child is the shell).
  const Outcome live = run("props " + ref + " --json -o p.json");
  const std::string cmd = "cd '" + dir_.string() + "' && QSPHERE_PLAN_PARENT=" + std::to_string(getpid()) + " '" QSPHERE_BIN
                          "' --quiet props " + ref + " > /dev/null 2>&1";
  EXPECT_EQ(live.code, 0);
  EXPECT_EQ(WEXITSTATUS(std::system(cmd.c_str())), 0);
  // A runner that has ended: the orphaned step does nothing and says why.
  const pid_t gone = spawn_shell("exit 0");
  waitpid(gone, nullptr, 0);
  const std::string orphan = "cd '" + dir_.string() + "' && QSPHERE_PLAN_PARENT=" + std::to_string(gone) + " '" QSPHERE_BIN
                             "' --quiet props " + ref + " -o q.json 2> err.txt";
  EXPECT_EQ(WEXITSTATUS(std::system(orphan.c_str())), 130);
  EXPECT_NE(slurp(dir_ / "err.txt").find("QSPHERE_PLAN_PARENT"), std::string::npos);
  EXPECT_FALSE(fs::exists(dir_ / "q.json"));
}
