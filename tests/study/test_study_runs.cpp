// Whole studies through the command (reproduce, pareto): every output written, reruns skip what
// is done, the same bytes at any thread and job count and after kills. The slow tests (label
// slow). Runs the built binary in a scratch directory.
#include "cli_fixture.hpp"

TEST_F(Cli, ParetoOnASmallCaseTabulatesEachWeightAgainstItsImpacts) {
  const std::string ref = data("particles/reference.json");
  const std::string scene = data("scenes/paper.toml");
  const std::string args = "pareto --reference " + ref + " --n 40 --scene " + scene +
                           " --weights 0,3,inf --impacts 300 --max-evals 300 --jobs 2 -o front";
  const Outcome r = run(args);
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_NE(r.out.find("| W |"), std::string::npos) << r.out;
  const fs::path f = dir_ / "front";
  EXPECT_NE(slurp(f / "pareto.svg").find("<svg"), std::string::npos);
  EXPECT_NE(slurp(f / "pareto.md").find("KS(F_max)"), std::string::npos);
  const auto rows = csv_rows(slurp(f / "pareto.csv"));
  ASSERT_EQ(rows.size(), 4u);  // header + 3 weights
  EXPECT_EQ(rows[1][0], "0");
  EXPECT_EQ(rows[2][0], "3");
  EXPECT_EQ(rows[3][0], "inf");
  EXPECT_EQ(rows[1][4], "") << "W = 0 is the depth goal alone: no contact goal";
  // Each row recomputed here from the files: the held-out depth error from the particle, the
  // paired mean difference and the two-sample KS distance from the two impacts.csv.
  auto column = [](const std::vector<std::vector<std::string>>& t, const std::string& name) {
    return std::size_t(std::find(t[0].begin(), t[0].end(), name) - t[0].begin());
  };
  const auto ref_rows = csv_rows(slurp(f / "impacts/reference/impacts.csv"));
  const std::size_t fc = column(ref_rows, "f_max");
  for (std::size_t i = 1; i < rows.size(); ++i) {
    const std::string name = "w" + rows[i][0];
    const auto meta = nlohmann::json::parse(slurp(f / "particles" / (name + ".json")))["meta"];
    EXPECT_NEAR(std::stod(rows[i][3]), double(meta["histogram_error_heldout_percent"]), 1e-12);
    const auto cand = csv_rows(slurp(f / "impacts" / name / "impacts.csv"));
    ASSERT_EQ(cand.size(), ref_rows.size());
    std::vector<double> a, b;
    double diff = 0, mean = 0;
    for (std::size_t k = 1; k < cand.size(); ++k) {
      a.push_back(std::stod(ref_rows[k][fc]));
      b.push_back(std::stod(cand[k][fc]));
      diff += b.back() - a.back();
      mean += a.back();
    }
    EXPECT_NEAR(std::stod(rows[i][5]), 100 * diff / mean, 1e-9) << name;  // every impact completes here
    std::sort(a.begin(), a.end());
    std::sort(b.begin(), b.end());
    double ks = 0;  // by brute force: the CDFs at every sample value
    for (double x : a) {
      const double fa = double(std::upper_bound(a.begin(), a.end(), x) - a.begin()) / double(a.size());
      const double fb = double(std::upper_bound(b.begin(), b.end(), x) - b.begin()) / double(b.size());
      ks = std::max(ks, std::abs(fa - fb));
    }
    for (double x : b) {
      const double fa = double(std::upper_bound(a.begin(), a.end(), x) - a.begin()) / double(a.size());
      const double fb = double(std::upper_bound(b.begin(), b.end(), x) - b.begin()) / double(b.size());
      ks = std::max(ks, std::abs(fa - fb));
    }
    EXPECT_NEAR(std::stod(rows[i][9]), ks, 1e-12) << name;
  }
  // The W = 0 particle is the plain optimiser's, byte for byte (apart from its wall time).
  ASSERT_EQ(run("optimize --reference " + ref + " --n 40 --seed 1 --max-evals 300 --max-seconds 0 -o plain.json").code, 0);
  EXPECT_EQ(without_run_fields(dir_ / "plain.json"), without_run_fields(f / "particles/w0.json"));
  // A rerun skips every step; a bad weight is refused before anything runs.
  const Outcome again = run(args);
  ASSERT_EQ(again.code, 0) << again.err;
  EXPECT_EQ(again.err.find("done in"), std::string::npos) << again.err;
  const Outcome bad = run("pareto --reference " + ref + " --n 40 --scene " + scene + " --weights 1,x -o bad");
  EXPECT_EQ(bad.code, 2);
  EXPECT_NE(bad.err.find("--weights"), std::string::npos) << bad.err;
}

TEST_F(Cli, ReproduceSmallStudyWritesEverythingAndRerunsNothing) {
  const Outcome r = run("reproduce --impacts 40 --optimize-evals 300 --rays 20000 -o study");
  ASSERT_EQ(r.code, 0) << r.err;
  const fs::path s = dir_ / "study";
  // Every output exists and parses.
  for (const char* p : {"reference", "a", "b", "c", "d", "sphere"}) {
    EXPECT_NO_THROW(qsphere::read_particle((s / "particles" / (std::string(p) + ".json")).string())) << p;
    EXPECT_EQ(slurp(s / "impacts" / p / "impacts.csv").substr(0, 6), "index,") << p;
    EXPECT_EQ(nlohmann::json::parse(slurp(s / "impacts" / p / "summary.json"))["count"], 40) << p;
  }
  for (const char* p : {"reference", "a", "b", "c", "d"}) {
    const std::string n = p;
    EXPECT_EQ(nlohmann::json::parse(slurp(s / "profiles" / (n + ".json")))["format"], "qsphere-exact-profile/1");
    EXPECT_EQ(slurp(s / "meshes" / (n + ".ply")).substr(0, 3), "ply");
    EXPECT_GT(fs::file_size(s / "meshes" / (n + ".stl")), 84u);
    EXPECT_GT(fs::file_size(s / "clumps" / (n + ".xyzr")), 0u);
    EXPECT_GT(fs::file_size(s / "clumps" / (n + ".liggghts")), 0u);
    EXPECT_EQ(slurp(s / "figures" / ("render_" + n + ".png")).substr(1, 3), "PNG");
  }
  for (const char* f : {"fig2b_reference_pz", "fig3_particles", "fig4_pz", "fig5_contacts", "fig6_fmax", "fig7_tc"}) {
    EXPECT_EQ(slurp(s / "figures" / (std::string(f) + ".png")).substr(1, 3), "PNG") << f;
    EXPECT_NE(slurp(s / "figures" / (std::string(f) + ".svg")).find("<svg"), std::string::npos) << f;
  }
  const std::string report = slurp(s / "report.md");
  for (const char* h : {"## 1. The particles", "## 2. The impacts", "## 3. What the paper's modelling choices do", "## 4. Are the particles", "## 7. Impact-equivalent particles"})
    EXPECT_NE(report.find(h), std::string::npos) << h;
  // Table 2's means equal those recomputed from impacts.csv; Table 1's z_mean those of the profiles.
  const auto t2 = csv_rows(slurp(s / "table2.csv"));
  ASSERT_EQ(t2.size(), 11u);  // header + reference, a-d, sphere, a*-d*
  for (std::size_t r = 1; r < t2.size(); ++r) {
    const auto& c = t2[r];
    ASSERT_GE(c.size(), 9u);
    const auto rows = csv_rows(slurp(s / "impacts" / c[0] / "impacts.csv"));
    double f = 0, t = 0;
    int n = 0;
    for (std::size_t i = 1; i < rows.size(); ++i) {
      const auto& v = rows[i];
      ASSERT_EQ(v.size(), 26u);  // the 26 columns of dem::kImpactColumns
      if (v[21] != "1") continue;  // the summary covers complete impacts only
      f += std::stod(v[7]);
      t += std::stod(v[8]);
      ++n;
    }
    ASSERT_GT(n, 0);
    // Printed with 17 digits; the mean is summed in the same order: only the last digit may differ.
    EXPECT_NEAR(std::stod(c[2]), f / n, 1e-12 * f / n) << c[0];
    EXPECT_NEAR(std::stod(c[5]), 1e6 * t / n, 1e-12 * 1e6 * t / n) << c[0];
  }
  const auto t1 = csv_rows(slurp(s / "table1.csv"));
  const std::size_t t1_rows = t1.size() - 1;
  for (std::size_t r = 1; r < t1.size(); ++r) {
    const auto& c = t1[r];
    const auto prof = nlohmann::json::parse(slurp(s / "profiles" / (fs::path(c[1]).stem().string() + ".json")));
    EXPECT_NEAR(std::stod(c[4]), 100 * double(prof["solid_angle"]["z_mean"]), 1e-6) << c[0];  // 6 decimals printed
  }
  EXPECT_EQ(t1_rows, 9u);  // reference, a-d, a*-d*
  EXPECT_EQ(report.find("nan"), std::string::npos);
  EXPECT_EQ(report.find("inf"), std::string::npos);
  // A second run with unchanged inputs skips every step.
  const Outcome again = run("reproduce --impacts 40 --optimize-evals 300 --rays 20000 -o study");
  ASSERT_EQ(again.code, 0) << again.err;
  EXPECT_EQ(again.err.find("done in"), std::string::npos) << again.err;
  // Changing only the impact count reruns the impacts and what depends on them, not the particles.
  const Outcome more = run("reproduce --impacts 50 --optimize-evals 300 --rays 20000 -o study");
  ASSERT_EQ(more.code, 0) << more.err;
  auto status_of = [&](const std::string& step) {
    std::istringstream lines(more.err);
    for (std::string l; std::getline(lines, l);)
      if (l.rfind(step + " ", 0) == 0) return l.find("unchanged") != std::string::npos ? std::string("skipped") : std::string("ran");
    return std::string("missing");
  };
  EXPECT_EQ(status_of("impact-reference"), "ran") << more.err;
  EXPECT_EQ(status_of("table2"), "ran") << more.err;
  EXPECT_EQ(status_of("plots"), "ran") << more.err;
  EXPECT_EQ(status_of("report"), "ran") << more.err;
  EXPECT_EQ(nlohmann::json::parse(slurp(s / "impacts/a/summary.json"))["count"], 50);
  for (const char* s2 : {"reference", "optimize-a", "optimize-d", "profile-a", "mesh-a-ply", "render-a", "table1"})
    EXPECT_EQ(status_of(s2), "skipped") << s2 << "\n" << more.err;
}

TEST_F(Cli, ReproduceWithEvaluationBudgetsGivesTheSameBytesAtAnyThreadsAndJobs) {
  // Runs of the same small study in three directories: one thread and one step at a time,
  // against two steps at once with two threads each (--threads 4 --jobs 2, and --realisations 1,
  // the default), and against a run killed three times and rerun. Every file is compared byte for
  // byte, JSON files without their wall-time fields (wall_time_s, time_s, run); the manifests are
  // not outputs.
  fs::create_directories(dir_ / "one");
  fs::create_directories(dir_ / "many");
  const std::string study = "reproduce --impacts 40 --optimize-evals 400 --rays 20000 -o study";
  const auto t0 = std::chrono::steady_clock::now();
  const Outcome a = run("--threads 1 " + study + " --jobs 1");
  const double wall = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  ASSERT_EQ(a.code, 0) << a.err;
  fs::rename(dir_ / "study", dir_ / "one/study");
  const Outcome b = run("--threads 4 " + study + " --jobs 2 --realisations 1");
  ASSERT_EQ(b.code, 0) << b.err;
  fs::rename(dir_ / "study", dir_ / "many/study");
  const fs::path one = dir_ / "one/study", many = dir_ / "many/study";
  // SIGKILL at random moments (a seeded draw in [0.1 s, half the uninterrupted run's time]), each time
  // after the steps it had started are gone, then a rerun: the same bytes as uninterrupted.
  const fs::path killed_dir = dir_ / "killed";
  fs::create_directories(killed_dir);
  {
    std::mt19937_64 rng(20261219);
    std::uniform_real_distribution<double> moment(0.1, std::max(0.2, 0.5 * wall));  // mid-run: the killed run is faster
    const std::string cmd = "cd '" + killed_dir.string() + "' && exec '" QSPHERE_BIN "' --quiet --threads 2 " + study +
                            " --jobs 2 > /dev/null 2>&1";
    for (int k = 0; k < 3; ++k) {
      const pid_t child = spawn_shell(cmd);
      ASSERT_GT(child, 0);
      usleep(useconds_t(1e6 * moment(rng)));
      kill(child, SIGKILL);
      int status = 0;
      waitpid(child, &status, 0);
      // The killed run's steps die with it (each asked for SIGTERM on its parent's death); wait
      // until no process works in the study's directory any more.
      for (int i = 0; i < 3000; ++i) {
        bool busy = false;
        for (const auto& e : fs::directory_iterator("/proc")) {
          std::error_code ec;
          if (fs::read_symlink(e.path() / "cwd", ec) == killed_dir && fs::read_symlink(e.path() / "exe", ec).filename() == "qsphere")
            busy = true;
        }
        if (!busy) break;
        usleep(10000);
      }
    }
    const std::string rerun = "cd '" + killed_dir.string() + "' && '" QSPHERE_BIN "' --quiet --threads 2 " + study +
                              " --jobs 2 > /dev/null 2>&1";
    ASSERT_EQ(std::system(rerun.c_str()), 0);
  }
  // The same files with the same bytes in all three; --realisations 1 given (the second run) is
  // the default, so no realisation file was written. (That the default study is unchanged by the
  // realisations code was checked against the binary before it.)
  const std::size_t compared = qsphere::test::expect_same_study(one, {many, killed_dir / "study"});
  EXPECT_GE(compared, 70u);  // particles, profiles, meshes, clumps, renders, impacts, tables, figures, report
  const auto meta = qsphere::read_particle((one / "particles/a.json").string()).meta;
  EXPECT_EQ(meta["evaluations"], 400) << "the budget is evaluations, not seconds";
  EXPECT_NE(slurp(one / "report.md").find("400 evaluations of optimisation per particle"), std::string::npos);
}

TEST_F(Cli, ReproduceRealisationsWriteTheirLayoutTable3AndRerunNothing) {
  const std::string study = "reproduce --impacts 40 --optimize-evals 200 --rays 20000 --realisations 3 -o study";
  const Outcome r = run(study);
  ASSERT_EQ(r.code, 0) << r.err;
  const fs::path s = dir_ / "study";
  const std::vector<std::pair<std::string, int>> samples = {{"reference", 300}, {"a", 160}, {"b", 100}, {"c", 80}, {"d", 40}};
  std::map<std::string, std::vector<double>> f_means;
  for (const auto& [name, n] : samples) {
    for (int k = 1; k <= 3; ++k) {
      const std::string tag = name + "-" + std::to_string(k);
      const auto p = qsphere::read_particle((s / "particles" / (tag + ".json")).string());
      EXPECT_EQ(p.particle.spheres.size(), std::size_t(n)) << tag;
      const auto sum = nlohmann::json::parse(slurp(s / "impacts" / tag / "summary.json"));
      EXPECT_EQ(sum["count"], 40) << tag;
      EXPECT_EQ(sum["seed"], 1) << tag << ": every realisation on the study's orientations";
      f_means[name].push_back(sum["statistics"]["f_max"]["mean"]);
    }
    // Realisation 1 is the study's own particle; the others are new particles.
    EXPECT_EQ(slurp(s / "particles" / (name + "-1.json")), slurp(s / "particles" / (name + ".json"))) << name;
    EXPECT_NE(slurp(s / "particles" / (name + "-2.json")), slurp(s / "particles" / (name + "-1.json"))) << name;
    EXPECT_NE(f_means[name][1], f_means[name][2]) << name;
  }
  // Table 3: one row per sample, its mean and SD recomputed from the realisations' summaries.
  const auto t3 = csv_rows(slurp(s / "table3.csv"));
  ASSERT_EQ(t3.size(), 6u);
  EXPECT_EQ(t3[0].size(), 13u);
  EXPECT_EQ(t3[0][3], "mean_f_max");
  for (std::size_t i = 1; i < t3.size(); ++i) {
    const auto& m = f_means[t3[i][0]];
    ASSERT_EQ(m.size(), 3u) << t3[i][0];
    const double mean = (m[0] + m[1] + m[2]) / 3;
    double ss = 0;
    for (double v : m) ss += (v - mean) * (v - mean);
    // Printed with 17 digits, summed in another order: a few ulps.
    EXPECT_NEAR(std::stod(t3[i][3]), mean, 1e-13 * mean) << t3[i][0];
    EXPECT_NEAR(std::stod(t3[i][4]), std::sqrt(ss / 2), 1e-9 * mean) << t3[i][0];
    EXPECT_LT(std::stod(t3[i][5]), std::stod(t3[i][4]));
    EXPECT_GT(std::stod(t3[i][6]), std::stod(t3[i][4]));
  }
  // Fig. 9's bars: the Student-t 95 % interval of the mean over 3 realisations (t_{0.975, 2}).
  // (The document is a named value: a range-for over a member of a temporary would read freed
  // memory, as AddressSanitizer found.)
  const auto rj = nlohmann::json::parse(slurp(s / "realisations.json"));
  for (const auto& smp : rj["samples"]) {
    const auto& q = smp["f_max"];
    EXPECT_NEAR(double(q["mean_ci"][1]) - double(q["mean"]), 4.302652729911275 * double(q["between_sd"]) / std::sqrt(3.0),
                1e-9 * double(q["mean"]));
  }
  EXPECT_EQ(rj["anova"]["f_max"]["optimised"]["groups"], 4);
  EXPECT_EQ(rj["anova"]["f_max"]["optimised"]["observations"], 12);
  EXPECT_EQ(rj["anova"]["f_max"]["all"]["groups"], 5);
  EXPECT_EQ(slurp(s / "figures/fig9_realisations.png").substr(1, 3), "PNG");
  const std::string report = slurp(s / "report.md");
  EXPECT_NE(report.find("## 6. N or chance? 3 realisations per sample"), std::string::npos);
  EXPECT_NE(report.find("η² = "), std::string::npos);
  EXPECT_EQ(report.find("nan"), std::string::npos);
  // A second run skips every step.
  const Outcome again = run(study);
  ASSERT_EQ(again.code, 0) << again.err;
  EXPECT_EQ(again.err.find("done in"), std::string::npos) << again.err;
}
