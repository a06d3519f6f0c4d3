// The interface a researcher meets, end to end through the built binary: physics guards on
// scenes, misspellings answered with the nearest name, every clump format read by content and
// kept in its own frame, progress in logs, and an interrupted optimisation that keeps its best.
#include <gtest/gtest.h>
#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <sstream>
#include <string>
#include <vector>

#include "scratch_dir.hpp"
#include "test_support.hpp"

namespace fs = std::filesystem;
using qsphere::test::Outcome;
using qsphere::test::slurp;

namespace {

const std::string kData = QSPHERE_DATA_DIR;

class Interface : public qsphere::test::ScratchDirTest {
 protected:
  Interface() : ScratchDirTest("qsphere_interface_") {}
  // Runs `qsphere ARGS` in the scratch directory with stderr to a file (not a terminal).
  Outcome run(const std::string& args, const std::string& env = "") {
    const fs::path out = dir_ / "stdout.txt", err = dir_ / "stderr.txt";
    const std::string cmd = "cd '" + dir_.string() + "' && " + env + " '" QSPHERE_BIN "' " + args + " < /dev/null > '" + out.string() +
                            "' 2> '" + err.string() + "'";
    const int status = std::system(cmd.c_str());
    Outcome r{WIFEXITED(status) ? WEXITSTATUS(status) : -1, slurp(out), slurp(err)};
    fs::remove(out);
    fs::remove(err);
    return r;
  }
  // The paper scene with `from` replaced by `to` (it must occur), its particle path made absolute.
  std::string scene(const std::string& name, const std::string& from = "", const std::string& to = "") {
    std::string s = slurp(kData + "/scenes/paper.toml");
    const auto p = s.find("../particles/");
    s.replace(p, 13, kData + "/particles/");
    if (!from.empty()) {
      const auto at = s.find(from);
      EXPECT_NE(at, std::string::npos) << from;
      if (at != std::string::npos) s.replace(at, from.size(), to);
    }
    std::ofstream(dir_ / name) << s;
    return name;
  }
  void write(const std::string& name, const std::string& text) { std::ofstream(dir_ / name) << text; }
};

TEST_F(Interface, ACoarseStepIsRefusedOrWarnedNamingDtAndTheContactTime) {
  // 1e-3 s and 5e-6 s (3 steps per contact): refused, nothing written.
  for (const char* dt : {"1e-3", "5e-6"}) {
    const Outcome r = run("impact " + scene("s.toml", "\ndt = 1e-7", std::string("\ndt = ") + dt) + " --count 20 -o out");
    EXPECT_EQ(r.code, 2) << dt << r.err;
    EXPECT_NE(r.err.find("integrator.dt (line 34)"), std::string::npos) << r.err;
    EXPECT_NE(r.err.find("shortest contact"), std::string::npos) << r.err;
    EXPECT_NE(r.err.find("1.55e-05 s"), std::string::npos) << r.err;  // the reference's, with its lever arm
    EXPECT_FALSE(fs::exists(dir_ / "out"));
  }
  // 1e-6 s (15 steps): runs, with the warning.
  const Outcome w = run("impact " + scene("s.toml", "\ndt = 1e-7", "\ndt = 1e-6") + " --count 20 -o out");
  EXPECT_EQ(w.code, 0) << w.err;
  EXPECT_NE(w.err.find("warning: s.toml: integrator.dt (line 34)"), std::string::npos) << w.err;
  EXPECT_NE(w.err.find("below 30"), std::string::npos) << w.err;
}

TEST_F(Interface, ValuesInTheWrongUnitAreWarnedByKeyAndUnit) {
  struct Case {
    std::string from, to, expect;
    int code = 0;
  };
  const std::vector<Case> cases = {
      {"E = 71e9                               # Pa", "E = 72e9\nrigid = false", ""},  // a control: no warning
      {"E = 71e9                               # Pa", "E = 72", "particle.material.E (line 12): E = 72 Pa"},
      {"scale = 2.5e-3", "scale = 2.5", "particle.scale (line 8): scale = 2.5 m"},
      // A thousandth of the mass shortens the contact 16-fold: the step is then refused too, and
      // the unit warning, printed first, says why.
      {"density = 2200", "density = 2.2", "particle.material.density (line 14): density = 2.2 kg/m^3", 2},
      {"v0 = 1.0", "v0 = 5000", "impacts.v0 (line 21): v0 = 5000 m/s"},
      {"rotation = \"isotropic\"", "rotation = \"isotropic\"\ngravity = [0, 0, 9.81]", "effects.gravity (line 31): gravity [0, 0, 9.81] m/s^2 points away from the wall"},
  };
  for (const auto& c : cases) {
    // --count 1 bounds the run whatever the value (E = 72 Pa makes one impact ~6e5 steps): the
    // warning comes before the impacts.
    const Outcome r = run("impact " + scene("u.toml", c.from, c.to) + " --count 1 -o out");
    EXPECT_EQ(r.code, c.code) << r.err;
    if (c.expect.empty()) {
      EXPECT_EQ(r.err.find("warning"), std::string::npos) << r.err;
    } else {
      EXPECT_NE(r.err.find("warning: u.toml: " + c.expect), std::string::npos) << "wanted " << c.expect << "\ngot " << r.err;
    }
    if (c.code == 2) EXPECT_NE(r.err.find("error: u.toml: integrator.dt"), std::string::npos) << r.err;
  }
}

TEST_F(Interface, ShippedScenesRunWithoutAWarning) {
  for (const auto& f : fs::directory_iterator(kData + "/scenes")) {
    const Outcome r = run("impact '" + f.path().string() + "' --count 50 -o out");
    EXPECT_EQ(r.code, 0) << f.path() << r.err;
    EXPECT_EQ(r.err.find("warning"), std::string::npos) << f.path() << "\n" << r.err;
    EXPECT_NE(r.err.find("every impact within 1e-03"), std::string::npos) << r.err;
  }
}

TEST_F(Interface, AMisspeltKeyIsUnknownWithTheNearestNotAMissingOne) {
  std::string s = slurp(kData + "/scenes/damped_friction_gravity.toml");
  s.replace(s.find("friction = 0.3"), 14, "frction = 0.3");
  write("f.toml", s);
  const Outcome r = run("impact f.toml -o out");
  EXPECT_EQ(r.code, 2);
  EXPECT_NE(r.err.find("effects.frction (line 28): unknown key (did you mean \"effects.friction\"?)"), std::string::npos) << r.err;
}

TEST_F(Interface, MisspeltSubcommandsAndOptionsGetTheNearestNameAndTheirHelp) {
  const Outcome a = run("optimise");
  EXPECT_EQ(a.code, 2);
  EXPECT_NE(a.err.find("unknown subcommand 'optimise' (did you mean 'optimize'?)"), std::string::npos) << a.err;
  const Outcome b = run("optimize --reference r.json --max-second 1 -o x.json");
  EXPECT_EQ(b.code, 2);
  EXPECT_NE(b.err.find("unknown option --max-second for 'optimize' (did you mean --max-seconds?)"), std::string::npos) << b.err;
  EXPECT_NE(b.err.find("Run 'qsphere optimize --help'"), std::string::npos) << b.err;
  const Outcome c = run("bench dme");
  EXPECT_NE(c.err.find("(did you mean 'dem'?)"), std::string::npos) << c.err;
  const Outcome h = run("help impact");
  EXPECT_EQ(h.code, 0);
  EXPECT_NE(h.out.find("Usage: qsphere impact"), std::string::npos) << h.out;
  EXPECT_EQ(run("help").code, 0);
}

// One clump, three files other codes wrote: x y z r, LIGGGHTS' sphere file, Yade's textClumps
// (as .txt, recognised by its header), all 3 mm off the origin.
const char* kBalls[] = {"3.0 1.0 0.5 0.6", "3.4 1.2 0.5 0.5", "2.7 0.8 0.9 0.45", "3.1 1.3 0.2 0.4"};

TEST_F(Interface, EveryClumpFormatGivesTheSamePropsImpactAndSupportInTheFilesFrame) {
  std::string xyzr, yade = "#format x_y_z_r_clumpId\n";
  for (const char* b : kBalls) xyzr += std::string(b) + "\n", yade += std::string(b) + " 7\n";
  write("c.xyzr", xyzr);
  write("c.liggghts", xyzr);
  write("c.txt", yade);
  std::vector<nlohmann::json> props;
  for (const char* f : {"c.xyzr", "c.liggghts", "c.txt"}) {
    const Outcome r = run("props " + std::string(f) + " --json");
    ASSERT_EQ(r.code, 0) << f << r.err;
    props.push_back(nlohmann::json::parse(r.out));
  }
  for (const auto& p : {props[1], props[2]}) {
    EXPECT_EQ(p["volume"], props[0]["volume"]);
    EXPECT_EQ(p["centroid"], props[0]["centroid"]);
    EXPECT_EQ(p["inertia"], props[0]["inertia"]);
  }
  // In the file's frame: the centroid lies among the balls (x near 3), not near 0.
  EXPECT_GT(props[0]["centroid"][0].get<double>(), 2.5);
  // Translated by (10, -20, 5): the same body, centroid translated to rounding.
  std::string moved;
  for (const char* b : kBalls) {
    std::istringstream in(b);
    double x, y, z, r;
    in >> x >> y >> z >> r;
    moved += std::to_string(x + 10) + " " + std::to_string(y - 20) + " " + std::to_string(z + 5) + " " + std::to_string(r) + "\n";
  }
  write("m.xyzr", moved);
  const auto pm = nlohmann::json::parse(run("props m.xyzr --json").out);
  const double shift[3] = {10, -20, 5};
  for (int i = 0; i < 3; ++i) EXPECT_NEAR(pm["centroid"][i].get<double>(), props[0]["centroid"][i].get<double>() + shift[i], 1e-12);
  EXPECT_NEAR(pm["volume"].get<double>(), props[0]["volume"].get<double>(), 1e-12);
  // Impact and support read them too, and agree.
  const std::string sc = scene("s.toml");
  std::vector<std::string> impacts, supports;
  for (const char* f : {"c.xyzr", "c.liggghts", "c.txt"}) {
    const Outcome i = run("impact " + sc + " --particle " + f + " --count 30 -o imp");
    ASSERT_EQ(i.code, 0) << f << i.err;
    impacts.push_back(slurp(dir_ / "imp" / "impacts.csv"));
    const Outcome s = run("support " + std::string(f) + " --scene " + sc + " --json");
    ASSERT_EQ(s.code, 0) << f << s.err;
    nlohmann::json j = nlohmann::json::parse(s.out);
    j.erase("particle");
    j.erase("version");
    j.erase("wall_time_s");
    supports.push_back(j.dump());
  }
  EXPECT_EQ(impacts[0], impacts[1]);
  EXPECT_EQ(impacts[0], impacts[2]);
  EXPECT_EQ(supports[0], supports[1]);
  EXPECT_EQ(supports[0], supports[2]);
}

TEST_F(Interface, MeshesAndYadeExportsStayInTheFilesFrame) {
  std::string yade = "#format x_y_z_r_clumpId\n";
  for (const char* b : kBalls) yade += std::string(b) + " 0\n";
  write("c.txt", yade);
  ASSERT_EQ(run("export c.txt --format yade -o back.txt").code, 0);
  // Yade → Yade: every coordinate as it was.
  std::istringstream a(yade), b(slurp(dir_ / "back.txt"));
  std::string la, lb;
  std::getline(a, la), std::getline(b, lb);
  EXPECT_EQ(la, lb);
  while (std::getline(a, la) && std::getline(b, lb)) {
    std::istringstream sa(la), sb(lb);
    for (int k = 0; k < 4; ++k) {
      double x, y;
      sa >> x, sb >> y;
      EXPECT_NEAR(x, y, 1e-15) << la << " | " << lb;
    }
  }
  // The mesh's vertices lie on the balls where the file put them.
  const Outcome m = run("mesh c.txt -o c.off --tolerance 1e-2");
  ASSERT_EQ(m.code, 0) << m.err;
  std::istringstream off(slurp(dir_ / "c.off"));
  std::string head;
  std::size_t nv = 0, nf = 0, ne = 0;
  off >> head >> nv >> nf >> ne;
  ASSERT_GT(nv, 0u);
  double worst = 0;
  for (std::size_t i = 0; i < nv; ++i) {
    double p[3];
    off >> p[0] >> p[1] >> p[2];
    double d = 1e300;  // distance to the union's boundary: min over balls of |p - c| - r, at most
    for (const char* bl : kBalls) {
      std::istringstream in(bl);
      double c[3], r;
      in >> c[0] >> c[1] >> c[2] >> r;
      d = std::min(d, std::abs(std::hypot(p[0] - c[0], p[1] - c[1], p[2] - c[2]) - r));
    }
    worst = std::max(worst, d);
  }
  EXPECT_LT(worst, 1e-12);  // vertices lie on the true surface (to rounding of 17-digit output)
}

TEST_F(Interface, AFileThatDoesNotParseNamesTheFormatThatReadsIt) {
  // Yade's columns without its header, under .xyzr: five fields where x y z r has four.
  write("y.xyzr", "1 0 0 0.5 3\n1.5 0 0 0.5 3\n");
  const Outcome r = run("props y.xyzr");
  EXPECT_EQ(r.code, 2);
  EXPECT_NE(r.err.find("--input-format yade"), std::string::npos) << r.err;
}

TEST_F(Interface, ProgressReachesALogFile) {
  const Outcome r = run("impact " + scene("s.toml") + " --count 100000 -o out", "QSPHERE_PROGRESS_SECONDS=0");
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_NE(r.err.find("impact: 100.0% (100000/100000 impacts"), std::string::npos) << r.err;
  EXPECT_NE(r.err.find("impacts/s)"), std::string::npos) << r.err;
  const Outcome q = run("--quiet impact " + scene("s.toml") + " --count 100000 -o out", "QSPHERE_PROGRESS_SECONDS=0");
  EXPECT_EQ(q.err.find("100.0%"), std::string::npos) << q.err;
}

TEST_F(Interface, SigintInOptimizeKeepsTheBestParticleMarkedInterrupted) {
  ASSERT_EQ(run("generate regular --seed 1 -o ref.json").code, 0);
  // Progress lines every 0.1 s in the log: the first that shows evaluations done is the cue.
  const std::string log = (dir_ / "log.txt").string();
  const std::string cmd = "cd '" + dir_.string() + "' && QSPHERE_PROGRESS_SECONDS=0.1 exec '" QSPHERE_BIN
                          "' optimize --reference ref.json --n 40 --seed 2 --rays 20000 --max-seconds 60 -o out.json > /dev/null 2> '" +
                          log + "'";
  const pid_t child = fork();
  ASSERT_GE(child, 0);
  if (child == 0) {
    execl("/bin/sh", "sh", "-c", cmd.c_str(), static_cast<char*>(nullptr));
    _exit(127);
  }
  // The budget is time, counted from the search's start: a line past 2 % (1.2 s of searching)
  // means evaluations were done. A count-based wait with a deadline, not a timing.
  auto percent = [&] {
    std::istringstream in(slurp(log));
    double best = -1;
    for (std::string line; std::getline(in, line);) {
      const auto c = line.find(": ");
      if (line.rfind("optimize", 0) == 0 && c != std::string::npos) best = std::max(best, std::atof(line.c_str() + c + 2));
    }
    return best;
  };
  bool searching = false;
  for (int i = 0; i < 2400 && !searching; ++i) {
    usleep(50000);
    searching = percent() >= 2;
  }
  ASSERT_TRUE(searching) << slurp(log);
  kill(child, SIGINT);
  int status = 0;
  waitpid(child, &status, 0);
  ASSERT_TRUE(WIFEXITED(status));
  EXPECT_EQ(WEXITSTATUS(status), 130);
  const std::string err = slurp(log);
  EXPECT_NE(err.find("interrupted after"), std::string::npos) << err;
  ASSERT_TRUE(fs::exists(dir_ / "out.json")) << err;
  const auto p = nlohmann::json::parse(slurp(dir_ / "out.json"));
  EXPECT_EQ(p["meta"]["interrupted"], true);
  EXPECT_GT(p["meta"]["evaluations"].get<std::uint64_t>(), 0u);
  EXPECT_EQ(p["spheres"].size(), 40u);
  // A valid particle: the other commands read it.
  EXPECT_EQ(run("props out.json").code, 0);
}

}  // namespace
