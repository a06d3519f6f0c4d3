// qsphere under mpirun (2 ranks, --oversubscribe): impact, reproduce and pareto give the bytes of
// one process, a rerun on another rank count redoes only what is missing, and a failure on any
// rank ends the run with its message and exit code instead of a hang (every run is bounded by
// `timeout`). Runs the built binary (QSPHERE_BIN) through QSPHERE_MPIEXEC in a scratch directory.
#include <gtest/gtest.h>
#include <sys/wait.h>
#include <unistd.h>

#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <set>
#include <string>

#include "study_compare.hpp"
#include "scratch_dir.hpp"
#include "test_support.hpp"

namespace fs = std::filesystem;
using qsphere::test::slurp;

namespace {

using qsphere::test::Outcome;

class Mpi : public qsphere::test::ScratchDirTest {
 protected:
  Mpi() : ScratchDirTest("qsphere_mpi_") {}

  // `args` as one process (ranks = 0) or under mpirun with `ranks` ranks. A hang would be a
  // failure, not a stuck suite: `timeout` ends a run after 10 minutes (exit 124).
  Outcome run(int ranks, const std::string& args) {
    const fs::path out = dir_ / "stdout.txt", err = dir_ / "stderr.txt";
    std::string launcher;
    if (ranks > 0) {
      // Shared memory without the single-copy mechanism (process_vm_readv), which container
      // seccomp profiles refuse: blocks of impacts above the eager limit would fail there.
      launcher = "env OMPI_MCA_btl_vader_single_copy_mechanism=none '" QSPHERE_MPIEXEC "' -np " + std::to_string(ranks) + " --oversubscribe";
      if (geteuid() == 0) launcher += " --allow-run-as-root";  // CI runs as root; OpenMPI refuses it otherwise
    }
    const std::string cmd = "cd '" + dir_.string() + "' && timeout -k 10 600 " + launcher + " '" QSPHERE_BIN "' --quiet " + args +
                            " < /dev/null > '" + out.string() + "' 2> '" + err.string() + "'";
    const int status = std::system(cmd.c_str());
    Outcome r{WIFEXITED(status) ? WEXITSTATUS(status) : -1, slurp(out), slurp(err)};
    fs::remove(out);
    fs::remove(err);
    return r;
  }

  // The steps a plan run reported as run ("done in") and as skipped.
  static std::pair<int, int> done_and_skipped(const std::string& err) {
    auto count = [&](const char* what) {
      int n = 0;
      for (std::size_t at = 0; (at = err.find(what, at)) != std::string::npos; ++at) ++n;
      return n;
    };
    return {count(" done in "), count("unchanged, skipped")};
  }
};

const std::string kScene = std::string(QSPHERE_DATA_DIR) + "/scenes/paper.toml";
const std::string kReference = std::string(QSPHERE_DATA_DIR) + "/particles/reference.json";

}  // namespace

TEST_F(Mpi, ImpactOnTwoRanksIsByteIdenticalToOneProcess) {
  // 301 impacts: blocks of 150 and 151, so an off-by-one at the seam would show.
  ASSERT_EQ(run(0, "--threads 2 impact '" + kScene + "' --impacts 301 --seed 7 -o one").code, 0);
  const Outcome r = run(2, "impact '" + kScene + "' --impacts 301 --seed 7 -o two");
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_EQ(slurp(dir_ / "one/impacts.csv"), slurp(dir_ / "two/impacts.csv"));
  auto s1 = nlohmann::json::parse(slurp(dir_ / "one/summary.json")), s2 = nlohmann::json::parse(slurp(dir_ / "two/summary.json"));
  EXPECT_EQ(s1["run"]["ranks"], 1);
  EXPECT_EQ(s2["run"]["ranks"], 2);
  s1.erase("run");
  s2.erase("run");
  EXPECT_EQ(s1, s2);
  // One summary line, from rank 0 (OpenMPI may add its own warnings on some machines).
  int summaries = 0;
  for (std::size_t at = 0; (at = r.err.find("impact: 301 impacts", at)) != std::string::npos; ++at) ++summaries;
  EXPECT_EQ(summaries, 1) << r.err;
  EXPECT_NE(r.err.find("2 ranks x "), std::string::npos) << r.err;
}

TEST_F(Mpi, ReproduceOnTwoRanksGivesTheBytesOfOneProcessAndAnyRankCountFinishesWhatIsMissing) {
  const std::string study = "reproduce --impacts 40 --optimize-evals 400 --rays 20000 -o study";
  fs::create_directories(dir_ / "one");
  const Outcome a = run(0, "--threads 1 " + study + " --jobs 1");
  ASSERT_EQ(a.code, 0) << a.err;
  fs::rename(dir_ / "study", dir_ / "one/study");
  const Outcome b = run(2, study);
  ASSERT_EQ(b.code, 0) << b.err;
  const auto [steps, none_skipped] = done_and_skipped(b.err);
  EXPECT_EQ(none_skipped, 0);
  EXPECT_GE(steps, 60);
  // Both ranks ran children (a child step's manifest names its rank; in-process steps, rank 0's
  // own work, name none).
  std::set<int> ranks;
  int in_process = 0;
  for (const auto& e : fs::directory_iterator(dir_ / "study/.steps"))
    if (e.path().extension() == ".json") {
      const auto m = nlohmann::json::parse(slurp(e.path()));
      if (m.contains("rank")) ranks.insert(m["rank"].get<int>());
      else ++in_process;
    }
  EXPECT_GE(in_process, 3);  // sphere, table2, report
  EXPECT_EQ(ranks, (std::set<int>{0, 1}));
  EXPECT_GE(qsphere::test::expect_same_study(dir_ / "one/study", {dir_ / "study"}), 70u);
  // One process reruns the two ranks' study: nothing to do.
  const Outcome c = run(0, study);
  ASSERT_EQ(c.code, 0) << c.err;
  EXPECT_EQ(done_and_skipped(c.err), std::make_pair(0, steps)) << c.err;
  // Outputs removed, then two ranks again: only their steps and what reads them run, to the same bytes.
  fs::remove(dir_ / "study/particles/d.json");
  fs::remove_all(dir_ / "study/impacts/sphere");
  const Outcome d = run(2, study);
  ASSERT_EQ(d.code, 0) << d.err;
  const auto [redone, skipped] = done_and_skipped(d.err);
  EXPECT_GT(redone, 2);
  EXPECT_LT(redone, steps / 2) << d.err;
  EXPECT_EQ(redone + skipped, steps);
  EXPECT_NE(d.err.find("optimize-d "), std::string::npos) << d.err;
  EXPECT_NE(d.err.find("impact-sphere "), std::string::npos) << d.err;
  qsphere::test::expect_same_study(dir_ / "one/study", {dir_ / "study"});
}

TEST_F(Mpi, ParetoOnTwoRanksGivesTheBytesOfOneProcess) {
  const std::string args = "pareto --reference '" + kReference + "' --n 24 --scene '" + kScene +
                           "' --weights 0,3 --impacts 60 --max-evals 150 -o front";
  fs::create_directories(dir_ / "one");
  const Outcome a = run(0, args + " --jobs 1");
  ASSERT_EQ(a.code, 0) << a.err;
  fs::rename(dir_ / "front", dir_ / "one/front");
  const Outcome b = run(2, args);
  ASSERT_EQ(b.code, 0) << b.err;
  EXPECT_EQ(a.out, b.out) << "the table on stdout, printed once";
  // pareto.csv, .md, .svg; two particles; impacts.csv and summary.json of the reference and each weight.
  EXPECT_EQ(qsphere::test::expect_same_study(dir_ / "one/front", {dir_ / "front"}), 3u + 2 + 3 * 2);
}

TEST_F(Mpi, AStepFailingOnAnotherRankFailsTheRunWithItsMessage) {
  // A scene that reads its orientations from a file: pareto's impacts pass --seed, which each
  // impact refuses (exit 2). The first impact goes to rank 1 (rank 0 is picked last).
  std::ofstream(dir_ / "q.csv") << "qw,qx,qy,qz\n1,0,0,0\n0,1,0,0\n";
  std::ofstream(dir_ / "files.toml") << "[particle]\nfile = \"" << kReference
                                     << "\"\nscale = 2.5e-3\nmass = \"enveloping-sphere\"\n"
                                        "[particle.material]\nE = 71e9\nnu = 0.17\ndensity = 2200\n"
                                        "[wall]\nE = 71e9\nnu = 0.17\n"
                                        "[impacts]\nv0 = 1.0\norientation_file = \"q.csv\"\n"
                                        "[integrator]\ndt = 1e-7\n";
  const Outcome r = run(2, "pareto --reference '" + kReference + "' --n 24 --scene files.toml --weights 0 --impacts 2 "
                           "--max-evals 50 -o front");
  EXPECT_EQ(r.code, 2) << r.err;
  EXPECT_NE(r.err.find("--seed"), std::string::npos) << r.err;
  EXPECT_NE(r.err.find("step impact-reference on rank 1 failed (exit 2)"), std::string::npos) << r.err;
  EXPECT_FALSE(fs::exists(dir_ / "front/pareto.md"));
}

TEST_F(Mpi, BadInputOnEveryRankExitsTwoNamingIt) {
  std::ofstream(dir_ / "bad.toml") << "[impacts]\ncount = -3\n";
  const Outcome r = run(2, "impact bad.toml -o out");
  EXPECT_EQ(r.code, 2) << r.err;
  EXPECT_NE(r.err.find("bad.toml"), std::string::npos) << r.err;
  EXPECT_FALSE(fs::exists(dir_ / "out"));
}
