// The interface a researcher meets, end to end through the built binary: physics guards on
// scenes, misspellings answered with the nearest name, every clump format read by content and
// kept in its own frame, progress in logs, and an interrupted optimisation that keeps its best.
#include <gtest/gtest.h>
#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <map>
#include <set>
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

using qsphere::test::expect_refused;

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
    const Outcome r = run("impact " + scene("s.toml", "\ndt = 1e-7", std::string("\ndt = ") + dt) + " --impacts 20 -o out");
    EXPECT_EQ(r.code, 2) << dt << r.err;
    EXPECT_NE(r.err.find("integrator.dt (line 34)"), std::string::npos) << r.err;
    EXPECT_NE(r.err.find("shortest contact"), std::string::npos) << r.err;
    EXPECT_NE(r.err.find("1.55e-05 s"), std::string::npos) << r.err;  // the reference's, with its lever arm
    EXPECT_FALSE(fs::exists(dir_ / "out"));
  }
  // 1e-6 s (15 steps): runs, with the warning.
  const Outcome w = run("impact " + scene("s.toml", "\ndt = 1e-7", "\ndt = 1e-6") + " --impacts 20 -o out");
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
    // --impacts 1 bounds the run whatever the value (E = 72 Pa makes one impact ~6e5 steps): the
    // warning comes before the impacts.
    const Outcome r = run("impact " + scene("u.toml", c.from, c.to) + " --impacts 1 -o out");
    EXPECT_EQ(r.code, c.code) << r.err;
    if (c.expect.empty()) {
      EXPECT_EQ(r.err.find("warning"), std::string::npos) << r.err;
    } else {
      EXPECT_NE(r.err.find("warning: u.toml: " + c.expect), std::string::npos) << "wanted " << c.expect << "\ngot " << r.err;
    }
    if (c.code == 2) { EXPECT_NE(r.err.find("error: u.toml: integrator.dt"), std::string::npos) << r.err; }
  }
}

TEST_F(Interface, ShippedScenesRunWithoutAWarning) {
  for (const auto& f : fs::directory_iterator(kData + "/scenes")) {
    const Outcome r = run("impact '" + f.path().string() + "' --impacts 50 -o out");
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
  expect_refused(run("optimise"), "unknown subcommand 'optimise' (did you mean 'optimize'?)");
  const Outcome b = run("optimize --reference r.json --max-second 1 -o x.json");
  expect_refused(b, "unknown option --max-second for 'optimize' (did you mean --max-seconds?)");
  EXPECT_NE(b.err.find("Run 'qsphere optimize --help'"), std::string::npos) << b.err;
  const Outcome c = run("bench dme");
  EXPECT_NE(c.err.find("(did you mean 'dem'?)"), std::string::npos) << c.err;
  // A rule of the library's options names the flag, not the struct.
  const Outcome r = run("generate regular --radius 1.5 -o g.json");
  expect_refused(r, "error: --radius: must be in (0, 1]");
  EXPECT_EQ(r.err.find("Options"), std::string::npos) << r.err;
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
    const Outcome i = run("impact " + sc + " --particle " + f + " --impacts 30 -o imp");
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
  const Outcome r = run("impact " + scene("s.toml") + " --impacts 100000 -o out", "QSPHERE_PROGRESS_SECONDS=0");
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_NE(r.err.find("impact: 100.0% (100000/100000 impacts"), std::string::npos) << r.err;
  EXPECT_NE(r.err.find("impacts/s)"), std::string::npos) << r.err;
  const Outcome q = run("--quiet impact " + scene("s.toml") + " --impacts 100000 -o out", "QSPHERE_PROGRESS_SECONDS=0");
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

namespace {

// impacts.csv's column `name` of the run in `dir`, NaN where the impact is not complete.
std::vector<double> column(const fs::path& dir, const std::string& name) {
  std::istringstream in(slurp(dir / "impacts.csv"));
  std::string line;
  std::getline(in, line);
  std::vector<std::string> head;
  {
    std::istringstream h(line);
    for (std::string c; std::getline(h, c, ',');) head.push_back(c);
  }
  const auto at = std::size_t(std::find(head.begin(), head.end(), name) - head.begin());
  const auto done = std::size_t(std::find(head.begin(), head.end(), "complete") - head.begin());
  std::vector<double> v;
  while (std::getline(in, line)) {
    std::vector<std::string> cells;
    std::istringstream r(line);
    for (std::string c; std::getline(r, c, ',');) cells.push_back(c);
    v.push_back(cells.at(done) == "1" ? std::stod(cells.at(at)) : NAN);
  }
  return v;
}

// The two-sample KS distance by brute force: the largest gap of the empirical CDFs at every value.
double ks_brute(const std::vector<double>& a, const std::vector<double>& b) {
  double d = 0;
  for (const auto* s : {&a, &b})
    for (double x : *s) {
      if (!std::isfinite(x)) continue;
      auto cdf = [&](const std::vector<double>& v) {
        double n = 0, le = 0;
        for (double y : v)
          if (std::isfinite(y)) n += 1, le += y <= x;
        return le / n;
      };
      d = std::max(d, std::abs(cdf(a) - cdf(b)));
    }
  return d;
}

}  // namespace

TEST_F(Interface, CompareAgreesWithAnIndependentPairedMeanAndKsDistance) {
  const std::string sc = scene("s.toml");
  ASSERT_EQ(run("impact " + sc + " --impacts 400 --seed 3 -o a").code, 0);
  ASSERT_EQ(run("impact " + sc + " --impacts 400 --seed 3 --mass solid -o b").code, 0);  // same orientations
  ASSERT_EQ(run("impact " + sc + " --impacts 300 --seed 4 -o c").code, 0);               // others
  const Outcome paired = run("compare a b --json --figure ab.svg");
  ASSERT_EQ(paired.code, 0) << paired.err;
  const auto j = nlohmann::json::parse(paired.out);
  EXPECT_EQ(j["format"], "qsphere-compare/1");
  EXPECT_EQ(j["paired"], true);
  EXPECT_TRUE(fs::exists(dir_ / "ab.svg"));
  for (const char* m : {"f_max", "t_contact", "restitution"}) {
    const std::vector<double> x = column(dir_ / "a", m), y = column(dir_ / "b", m);
    double sum = 0;
    std::size_t n = 0;
    for (std::size_t i = 0; i < x.size(); ++i)
      if (std::isfinite(x[i]) && std::isfinite(y[i])) sum += x[i] - y[i], ++n;
    // Both are sums of the same 400 doubles in the same order, from 17-digit CSV values.
    EXPECT_NEAR(j["metrics"][m]["difference"].get<double>(), sum / double(n), 1e-12 * std::abs(sum / double(n)) + 1e-300) << m;
    EXPECT_EQ(j["metrics"][m]["ks_distance"].get<double>(), ks_brute(x, y)) << m;
    EXPECT_EQ(j["metrics"][m]["test"], "paired t");
  }
  EXPECT_NE(j["metrics"]["f_max"]["difference"].get<double>(), 0.0) << "the mass models differ";
  // Different orientations: Welch and KS, on one common histogram range.
  const auto k = nlohmann::json::parse(run("compare a c --json").out);
  EXPECT_EQ(k["paired"], false);
  EXPECT_EQ(k["metrics"]["f_max"]["test"], "Welch t");
  EXPECT_EQ(k["metrics"]["t_contact"]["ks_distance"].get<double>(), ks_brute(column(dir_ / "a", "t_contact"), column(dir_ / "c", "t_contact")));
  const auto& h = k["metrics"]["f_max"]["histogram"];
  std::uint64_t na = 0, nc = 0;
  for (auto v : h["counts_a"]) na += v.get<std::uint64_t>();
  for (auto v : h["counts_b"]) nc += v.get<std::uint64_t>();
  EXPECT_EQ(na, 400u);  // every value inside the common range
  EXPECT_EQ(nc, 300u);
  // A run against itself: no difference.
  const Outcome self = run("compare a a");
  EXPECT_EQ(self.code, 0);
  EXPECT_NE(self.out.find("no difference"), std::string::npos) << self.out;
  const auto s = nlohmann::json::parse(run("compare a a/summary.json --json").out);
  EXPECT_EQ(s["identical"], true);
  for (const char* m : {"f_max", "t_contact", "contacts_max", "restitution"}) {
    EXPECT_EQ(s["metrics"][m]["difference"].get<double>(), 0.0);
    EXPECT_EQ(s["metrics"][m]["ks_distance"].get<double>(), 0.0);
  }
  EXPECT_EQ(run("compare a nowhere").code, 2);
}

TEST_F(Interface, FlagsThatWouldBeIgnoredAreRefusedNamingBoth) {
  const std::string ref = kData + "/particles/reference.json";
  const Outcome r = run("profile " + ref + " --exact --rays 1000");
  EXPECT_EQ(r.code, 2);
  EXPECT_NE(r.err.find("--rays"), std::string::npos) << r.err;
  EXPECT_NE(r.err.find("--exact"), std::string::npos) << r.err;
  EXPECT_EQ(run("profile " + ref + " --random --exact").code, 2);
  EXPECT_EQ(run("profile " + ref + " --force").code, 2);     // --force needs --exact
  EXPECT_EQ(run("profile " + ref + " --seed 3").code, 2);    // --seed needs --random
  // Former names still work, with a warning naming the new one.
  const Outcome f = run("profile " + ref + " --exact --tol 1e-6 --bins 5");
  EXPECT_EQ(f.code, 0) << f.err;
  EXPECT_NE(f.err.find("--tol is now --tolerance"), std::string::npos) << f.err;
}

namespace {

// The rows of docs/vocabulary.md's first table: option names (long form) → the commands listed,
// and Python keyword → the functions listed. "(global)" rows are skipped for commands.
struct Vocabulary {
  std::map<std::string, std::set<std::string>> commands, functions;
};
std::set<std::string> split_list(const std::string& cell) {
  std::set<std::string> out;
  std::istringstream in(cell);
  for (std::string w; std::getline(in, w, ',');) {
    const auto b = w.find_first_not_of(' '), e = w.find_last_not_of(' ');
    if (b != std::string::npos) out.insert(w.substr(b, e - b + 1));
  }
  return out;
}
std::string unquote(std::string c) {
  c.erase(std::remove(c.begin(), c.end(), '`'), c.end());
  const auto b = c.find_first_not_of(' '), e = c.find_last_not_of(' ');
  return b == std::string::npos ? "" : c.substr(b, e - b + 1);
}
Vocabulary read_vocabulary() {
  Vocabulary v;
  std::istringstream in(slurp(std::string(QSPHERE_SOURCE_DIR) + "/docs/vocabulary.md"));
  bool table = false;
  for (std::string line; std::getline(in, line);) {
    if (line.rfind("| option |", 0) == 0) {
      table = true;
      continue;
    }
    if (!table) continue;
    if (line.rfind("|", 0) != 0) break;  // the end of the first table
    if (line.rfind("|---", 0) == 0) continue;
    std::vector<std::string> cells;
    std::istringstream r(line.substr(1));
    for (std::string c; std::getline(r, c, '|');) cells.push_back(c);
    if (cells.size() < 5) continue;
    std::string option = unquote(cells[0]);
    if (const auto comma = option.rfind(", "); comma != std::string::npos) option = option.substr(comma + 2);  // "-o, --output"
    const std::string keyword = unquote(cells[1]);
    if (!option.empty() && cells[3].find("(global)") == std::string::npos) v.commands[option] = split_list(cells[3]);
    if (!keyword.empty()) v.functions[keyword] = split_list(cells[4]);
  }
  return v;
}

}  // namespace

TEST_F(Interface, SharedOptionsAreTheVocabularyTable) {
  const Vocabulary v = read_vocabulary();
  ASSERT_GT(v.commands.size(), 20u);
  const std::vector<std::string> subcommands = {"generate regular", "rho", "profile", "props", "mesh", "export", "bench accuracy",
                                                "bench dem", "optimize", "table1", "impact", "support", "render", "reproduce",
                                                "pareto", "compare", "fit"};
  // Every subcommand is in the table's output row, so the list above misses none.
  EXPECT_EQ(v.commands.at("--output").size(), subcommands.size());
  std::map<std::string, std::set<std::string>> used;  // option → subcommands whose --help shows it
  for (const std::string& c : subcommands) {
    const Outcome h = run(c + " --help");
    ASSERT_EQ(h.code, 0) << c;
    std::istringstream in(h.out);
    bool options = false, last = false;  // last: in "Options:", which a blank line ends (the footer follows)
    for (std::string line; std::getline(in, line);) {
      if (line.rfind("Positionals:", 0) == 0 || line.rfind("Options:", 0) == 0) options = true, last = line[0] == 'O';
      if (line.empty() && last) break;
      if (!options || line.size() < 3 || line.rfind("  ", 0) != 0 || line[2] == ' ') continue;
      std::string name = line.substr(2, line.find(' ', 2) - 2);
      if (const auto comma = name.find(','); comma != std::string::npos) name = name.substr(comma + 1);  // "-o,--output"
      if (name == "--help") continue;
      used[name].insert(c);
    }
  }
  for (const auto& [name, where] : used) {
    if (where.size() < 2 && !v.commands.count(name)) continue;  // one command's own option
    ASSERT_TRUE(v.commands.count(name)) << name << " is shared by " << where.size() << " commands but not in docs/vocabulary.md";
    EXPECT_EQ(where, v.commands.at(name)) << name << ": the table lists other commands than --help shows";
  }
  for (const auto& [name, where] : v.commands) EXPECT_TRUE(used.count(name)) << name << " is in the table but no command has it";
  // The former names are hidden from --help and still accepted, with a warning.
  EXPECT_FALSE(used.count("--count") || used.count("--tol") || used.count("--normals"));
  const Outcome former = run("impact " + scene("s.toml") + " --count 3 -o out");
  EXPECT_EQ(former.code, 0) << former.err;
  EXPECT_NE(former.err.find("--count is now --impacts"), std::string::npos) << former.err;
}

namespace {
bool on_path(const std::string& program) { return std::system(("command -v " + program + " > /dev/null 2>&1").c_str()) == 0; }
std::vector<double> numbers_after(const std::string& text, const std::string& key, std::size_t n) {
  std::vector<double> v;
  std::istringstream in(text.substr(text.find(key) + key.size()));
  for (std::size_t i = 0; i < n; ++i) {
    double x;
    in >> x;
    v.push_back(x);
  }
  return v;
}
}  // namespace

TEST_F(Interface, ExportsCarryTheExactMassAndInertiaWithCommandsTheCodesRun) {
  const std::string ref = kData + "/particles/reference.json";
  const auto props = nlohmann::json::parse(run("props " + ref + " --scale 0.0025 --density 2200 --json").out);
  const double mass = props["mass"];
  std::vector<double> moments;
  for (auto v : props["principal_moments"]) moments.push_back(v);
  std::sort(moments.begin(), moments.end());
  // LIGGGHTS: mass and the full inertia tensor in the template command.
  ASSERT_EQ(run("export " + ref + " --format liggghts --scale 0.0025 --density 2200 -o c.lig").code, 0);
  const std::string lig = slurp(dir_ / "c.lig.in");
  EXPECT_NE(lig.find("spheres file c.lig "), std::string::npos) << lig;
  EXPECT_NEAR(numbers_after(lig, " mass ", 1)[0] / mass, 1, 1e-15);
  const std::vector<double> I = numbers_after(lig, " inertia_tensor ", 6);  // Ixx Ixy Ixz Iyy Iyz Izz
  const auto& T = props["inertia"];
  EXPECT_NEAR(I[0], T[0][0].get<double>(), 1e-15 * I[0]);
  EXPECT_NEAR(I[1], T[0][1].get<double>(), 1e-15 * I[0]);
  EXPECT_NEAR(I[3], T[1][1].get<double>(), 1e-15 * I[0]);
  EXPECT_NEAR(I[5], T[2][2].get<double>(), 1e-15 * I[0]);
  // Yade: the script run against stand-ins for Yade's objects (Yade itself where installed): the
  // clump gets the exact mass and each of its axes the exact moment of the same rank.
  ASSERT_EQ(run("export " + ref + " --format yade --scale 0.0025 --density 2200 -o c.txt").code, 0);
  write("stub.py",
        "import json, sys\n"
        "class Vector3(list):\n"
        "    def __init__(self, *v): super().__init__(v)\n"
        "class State: pass\n"
        "class Body:\n"
        "    def __init__(self): self.state = State()\n"
        "class Bodies(dict):\n"
        "    def appendClumped(self, members):\n"
        "        b = Body(); b.state.mass = 1.0; b.state.inertia = Vector3(3.0, 1.0, 2.0)  # Yade's estimate, in its order\n"
        "        self[7] = b; b.members = members\n"
        "        return 7, list(range(len(members)))\n"
        "class Omega: bodies = Bodies()\n"
        "O = Omega()\n"
        "def sphere(c, r): return (tuple(c), r)\n"
        "g = {'O': O, 'sphere': sphere, '__name__': '__main__'}\n"
        "sys.modules['yade'] = type(sys)('yade'); sys.modules['yade'].Vector3 = Vector3\n"
        "exec(open('c.txt.py').read(), g)\n"
        "b = O.bodies[7]\n"
        "print(json.dumps({'mass': b.state.mass, 'inertia': list(b.state.inertia), 'members': len(b.members)}))\n");
  if (on_path("/usr/bin/python3")) {
    const std::string cmd = "cd '" + dir_.string() + "' && /usr/bin/python3 stub.py > yade.json 2> yade.err";
    ASSERT_EQ(std::system(cmd.c_str()), 0) << slurp(dir_ / "yade.err");
    const auto j = nlohmann::json::parse(slurp(dir_ / "yade.json"));
    EXPECT_NEAR(j["mass"].get<double>() / mass, 1, 1e-15);
    EXPECT_EQ(j["members"], 300);
    // Yade's axes ranked 3, 1, 2: the largest exact moment on axis 0, the smallest on axis 1.
    EXPECT_NEAR(j["inertia"][0].get<double>(), moments[2], 1e-15 * moments[2]);
    EXPECT_NEAR(j["inertia"][1].get<double>(), moments[0], 1e-15 * moments[2]);
    EXPECT_NEAR(j["inertia"][2].get<double>(), moments[1], 1e-15 * moments[2]);
  }
  // LAMMPS: the molecule, the body file and the script; where LAMMPS is installed it runs them and
  // reports the body it integrates.
  ASSERT_EQ(run("export " + ref + " --format lammps --scale 0.0025 --density 2200 -o c.mol").code, 0);
  const std::string body = slurp(dir_ / "c.mol.body");
  std::istringstream bl(body.substr(body.find("\n1 ") + 1));
  std::vector<double> b(11);
  for (double& x : b) bl >> x;
  EXPECT_EQ(b[0], 1);
  EXPECT_NEAR(b[1] / mass, 1, 1e-15);
  std::vector<double> bm = {b[5], b[6], b[7]};
  std::sort(bm.begin(), bm.end());
  for (int k = 0; k < 3; ++k) EXPECT_NEAR(bm[k], moments[k], 1e-15 * moments[2]);
  const std::string script = slurp(dir_ / "c.mol.in");
  for (const char* cmd : {"molecule clump c.mol", "create_atoms 0 single 0 0 0 mol clump", "fix clump all rigid/small molecule infile c.mol.body"})
    EXPECT_NE(script.find(cmd), std::string::npos) << cmd;
  if (on_path("lmp")) {
    write("in.check", script + "thermo_style custom step atoms\ncompute rb all rigid/local clump mass inertiax inertiay inertiaz\n"
                               "dump d all local 1 body.dump c_rb[*]\ndump_modify d format float %.17g\nrun 0\n");
    const std::string cmd = "cd '" + dir_.string() + "' && lmp -in in.check -log none -screen none > lmp.out 2>&1";
    ASSERT_EQ(std::system(cmd.c_str()), 0) << slurp(dir_ / "lmp.out");
    const std::string dump = slurp(dir_ / "body.dump");
    std::istringstream last(dump.substr(dump.rfind("ENTRIES")));
    std::string line;
    std::getline(last, line);
    std::vector<double> got(4);
    for (double& x : got) last >> x;
    EXPECT_NEAR(got[0] / mass, 1, 1e-14) << dump;
    std::vector<double> gm = {got[1], got[2], got[3]};
    std::sort(gm.begin(), gm.end());
    for (int k = 0; k < 3; ++k) EXPECT_NEAR(gm[k] / moments[k], 1, 1e-12) << k;
  } else {
    std::fprintf(stderr, "LAMMPS (lmp) is not installed: its run of the script is skipped\n");
  }
  // A mass-carrying export with the default scale and density says so.
  const Outcome d = run("export " + ref + " --format lammps -o d.mol");
  EXPECT_NE(d.err.find("the default --scale 1 and the default --density 1"), std::string::npos) << d.err;
}
