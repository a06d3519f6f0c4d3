// The qsphere command end to end: outputs, determinism, and bad input → message, exit 2, nothing
// written. Runs the built binary (QSPHERE_BIN) in a scratch directory.
#include "cli_fixture.hpp"

TEST_F(Cli, GenerateRegularSameSeedSameBytes) {
  ASSERT_EQ(run("generate regular --n 300 --radius 0.2 --depth 0.05 --seed 5 -o a.json").code, 0);
  ASSERT_EQ(run("generate regular --n 300 --radius 0.2 --depth 0.05 --seed 5 -o b.json").code, 0);
  ASSERT_EQ(run("generate regular --n 300 --radius 0.2 --depth 0.05 --seed 6 -o c.json").code, 0);
  EXPECT_EQ(slurp(dir_ / "a.json"), slurp(dir_ / "b.json"));
  EXPECT_NE(slurp(dir_ / "a.json"), slurp(dir_ / "c.json"));
  const auto pf = qsphere::read_particle((dir_ / "a.json").string());
  EXPECT_EQ(pf.particle.spheres.size(), 300u);
  EXPECT_EQ(pf.meta["seed"], 5);
  EXPECT_EQ(files_in_dir(), 3u);
}

TEST_F(Cli, RhoPrintsExactValuesAndNanForHoles) {
  std::ofstream(dir_ / "p.json") << R"({"format": "qsphere-particle/1", "enveloping_radius": 1,
    "spheres": [[0, 0, 0.7, 0.3]]})";
  const Outcome r = run("rho p.json", "0 0 1\n# comment\n\n0 0 -1\n0 0.1 2\n");
  ASSERT_EQ(r.code, 0) << r.err;
  std::istringstream s(r.out);
  std::string l1, l2, l3;
  s >> l1 >> l2 >> l3;
  EXPECT_EQ(l1, "1");
  EXPECT_EQ(l2, "nan");
  const qsphere::Particle p = qsphere::read_particle((dir_ / "p.json").string()).particle;
  EXPECT_EQ(std::stod(l3), qsphere::radial_distance_brute_force(p, Eigen::Vector3d(0, 0.1, 2).normalized())->rho);
  const Outcome a = run("rho p.json --angles", "0 0\n3.141592653589793 0\n");
  ASSERT_EQ(a.code, 0) << a.err;
  EXPECT_EQ(a.out.substr(0, 2), "1\n");
}

TEST_F(Cli, RhoRejectsBadDirectionLines) {
  std::ofstream(dir_ / "p.json") << R"({"format": "qsphere-particle/1", "enveloping_radius": 1, "spheres": [[0, 0, 0, 1]]})";
  for (const std::string bad : {"1 0 0\n1 0\n", "1 0 0\n0 0 0\n", "1 0 0\nx y z\n", "1 0 0\n1 2 3 4\n"}) {
    const Outcome r = run("rho p.json", bad);
    EXPECT_EQ(r.code, 2) << bad;
    EXPECT_NE(r.err.find("<stdin>: line 2"), std::string::npos) << r.err;
    EXPECT_TRUE(r.out.empty());
  }
}

TEST_F(Cli, ProfileJsonHasEveryStatistic) {
  ASSERT_EQ(run("generate regular --seed 1 -o ref.json").code, 0);
  const Outcome r = run("profile ref.json --rays 20000 --bins 12 --json");
  ASSERT_EQ(r.code, 0) << r.err;
  const auto j = nlohmann::json::parse(r.out);
  for (const char* k : {"z_mean", "z_median", "z_max", "z_min", "z_std", "hole_fraction", "rays", "wall_time_s"})
    EXPECT_TRUE(j.contains(k)) << k;
  EXPECT_EQ(j["histogram"]["p"].size(), 12u);
  EXPECT_EQ(j["histogram"]["edges"].size(), 13u);
  for (const char* k : {"Sa", "Sq", "Ssk", "Sku", "Sp", "Sv", "Sz"}) EXPECT_TRUE(j["iso25178"].contains(k)) << k;
  EXPECT_EQ(run("profile ref.json --rays 20000 --json -o prof.json").code, 0);
  EXPECT_TRUE(fs::exists(dir_ / "prof.json"));
  EXPECT_EQ(run("profile ref.json --rays 1000 --random --seed 3 --measure paper-angles").code, 0);
}

TEST_F(Cli, EveryBadParticleFileExitsTwoAndWritesNothing) {
  const std::pair<const char*, const char*> cases[] = {
      {"malformed.json", "malformed JSON"},
      {"wrong_format.json", "format: wrong format tag"},
      {"missing_format.json", "format: missing format tag"},
      {"empty_spheres.json", "spheres: the sphere list is empty"},
      {"nonfinite.json", "malformed JSON"},
      {"negative_radius.json", "spheres[2]: radius must be > 0"},
      {"zero_radius.json", "spheres[0]: radius must be > 0"},
      {"outside_envelope.json", "spheres[1]: subsphere reaches outside the enveloping sphere"},
      {"unknown_key.json", "colour: unknown key"},
      {"short_entry.json", "spheres[0]: must be an array of 4 numbers"},
  };
  for (const auto& [file, message] : cases) {
    const Outcome r = run("profile '" + invalid(file) + "' --rays 1000 --json -o out.json");
    EXPECT_EQ(r.code, 2) << file;
    EXPECT_NE(r.err.find(file), std::string::npos) << "names the file: " << r.err;
    EXPECT_NE(r.err.find(message), std::string::npos) << r.err;
    EXPECT_EQ(files_in_dir(), 0u) << file << ": something was written";
    const Outcome q = run("rho '" + invalid(file) + "'", "0 0 1\n");
    EXPECT_EQ(q.code, 2) << file;
    EXPECT_TRUE(q.out.empty()) << file;
  }
}

TEST_F(Cli, BadOptionsExitTwoAndWriteNothing) {
  EXPECT_EQ(run("generate regular --n 300 --depth 0.9 -o x.json").code, 2);
  EXPECT_EQ(run("generate regular --grid icosphere --n 300 -o x.json").code, 2);
  EXPECT_EQ(run("generate regular --n 0 -o x.json").code, 2);
  EXPECT_EQ(run("generate regular --colour red -o x.json").code, 2);
  EXPECT_EQ(run("frobnicate").code, 2);
  EXPECT_EQ(run("profile missing.json").code, 2);
  EXPECT_EQ(files_in_dir(), 0u);
}

TEST_F(Cli, WriteFailuresAreReportedNotSwallowed) {
  ASSERT_EQ(run("generate regular --seed 1 -o ref.json").code, 0);
  const Outcome nodir = run("generate regular --seed 1 -o no/such/dir/x.json");
  EXPECT_EQ(nodir.code, 2);
  EXPECT_NE(nodir.err.find("no/such/dir/x.json"), std::string::npos) << nodir.err;
  // A full device: the in-place write fails and the device node is left alone.
  EXPECT_NE(run("profile ref.json --rays 1000 -o /dev/full").code, 0);
  EXPECT_TRUE(fs::is_character_file("/dev/full")) << "the device was replaced by a file";
  const std::string full = "cd '" + dir_.string() + "' && echo '0 0 1' | '" QSPHERE_BIN "' rho ref.json > /dev/full 2>/dev/null";
  EXPECT_NE(std::system(full.c_str()), 0) << "stdout write errors must not exit 0";
  EXPECT_EQ(run("rho ref.json --directions .", "").code, 2) << "a directory is bad input";
  EXPECT_EQ(files_in_dir(), 1u);
}

// A full disk, simulated by a file-size limit of zero (RLIMIT_FSIZE; SIGXFSZ ignored, so write()
// fails with EFBIG as it would with ENOSPC): every command that writes ends with exit 2 and a
// message naming the file, and leaves no file and no temporary behind.
TEST_F(Cli, EveryWriterReportsAFullDiskAndLeavesNoFile) {
  ASSERT_EQ(run("generate regular --seed 1 -o ref.json").code, 0);
  std::ofstream(dir_ / "dirs.txt") << "0 0 1\n";
  const std::string data = QSPHERE_DATA_DIR;
  const std::vector<std::pair<std::string, std::string>> writers = {
      {"generate regular --seed 1 -o out.json", "out.json"},
      {"rho ref.json --directions dirs.txt -o out.txt", "out.txt"},
      {"profile ref.json --rays 1000 -o out.txt", "out.txt"},
      {"profile ref.json --exact --tolerance 1e-6 -o out.txt", "out.txt"},
      {"props ref.json -o out.txt", "out.txt"},
      {"mesh ref.json --tolerance 0.05 -o out.off", "out.off"},
      {"export ref.json --format yade -o out.py", "out.py"},
      {"support ref.json --scene " + data + "/scenes/paper.toml -o out.txt", "out.txt"},
      {"render ref.json --size 32 -o out.png", "out.png"},
      {"table1 ref.json -o out.md", "out.md"},
      {"table1 ref.json --csv out.csv", "out.csv"},
      {"impact " + data + "/scenes/paper.toml --particle ref.json --impacts 20 -o out", "out/impacts.csv"},
      {"optimize --reference ref.json --n 40 --max-evals 50 --rays 2000 -o out.json", "out.json"},
      {"bench dem " + data + "/scenes/sphere.toml --impacts 2 --timing 2 -o out.txt", "out.txt"},
  };
  // The limit holds for the command alone; its messages go through a pipe to a process without it.
  const fs::path script = fs::temp_directory_path() / ("qsphere_full_disk_" + std::to_string(getpid()) + ".sh");
  const fs::path err = fs::temp_directory_path() / ("qsphere_full_disk_" + std::to_string(getpid()) + ".log");
  for (const auto& [args, file] : writers) {
    std::ofstream(script) << "cd '" << dir_.string() << "' || exit 99\n"
                          << "(trap '' XFSZ; ulimit -f 0; exec '" QSPHERE_BIN "' --quiet " << args
                          << " 2>&1 >/dev/null) | cat > '" << err.string() << "'\nexit ${PIPESTATUS[0]}\n";
    const int status = std::system(("bash '" + script.string() + "'").c_str());
    const std::string msg = slurp(err);
    fs::remove(err);
    EXPECT_TRUE(WIFEXITED(status)) << args;
    EXPECT_EQ(WEXITSTATUS(status), 2) << args << ": " << msg;
    EXPECT_NE(msg.find(file), std::string::npos) << args << ": " << msg;
    EXPECT_NE(msg.find("write failed"), std::string::npos) << args << ": " << msg;
    EXPECT_EQ(files_in_dir(), 2u) << args << ": only ref.json and dirs.txt may be there";
  }
  fs::remove(script);
  // Results printed to a full stdout: the same, naming <stdout>.
  for (const std::string args : {"props ref.json", "profile ref.json --rays 1000", "table1 ref.json"}) {
    const std::string cmd = "cd '" + dir_.string() + "' && '" QSPHERE_BIN "' --quiet " + args + " > /dev/full 2> err.log";
    const int status = std::system(cmd.c_str());
    EXPECT_EQ(WEXITSTATUS(status), 2) << args;
    EXPECT_NE(slurp(dir_ / "err.log").find("<stdout>: write failed"), std::string::npos) << args;
    fs::remove(dir_ / "err.log");
  }
}

// 10⁵ subspheres of radius 0.998 R within 1e-3 R of O (5·10⁹ overlapping pairs): what casts
// many rays through them (each meets all 10⁵ balls) refuses at once, naming the file and the
// bound, and writes nothing; ρ along given directions and the mass properties still answer.
TEST_F(Cli, HundredThousandHeavilyOverlappingSubspheresGiveMassPropertiesAndRefuseRayCastWorkAtOnce) {
  std::mt19937_64 rng(3);
  std::uniform_real_distribution<double> u(-1, 1);
  std::ostringstream f;
  f << R"({"format": "qsphere-particle/1", "enveloping_radius": 1, "spheres": [)";
  for (int k = 0; k < 100000;) {
    const double x = u(rng), y = u(rng), z = u(rng);
    if (x * x + y * y + z * z > 1) continue;
    f << (k ? ",\n" : "") << "[" << 1e-3 * x << ", " << 1e-3 * y << ", " << 1e-3 * z << ", 0.998]";
    ++k;
  }
  f << "]}";
  std::ofstream(dir_ / "big.json") << f.str();
  for (const std::string args : {"profile big.json --rays 100 -o out.txt",
                                 "profile big.json --exact -o out.txt", "mesh big.json -o out.off",
                                 "render big.json -o out.off"}) {
    const Outcome o = run(args);
    EXPECT_EQ(o.code, 2) << args;
    EXPECT_NE(o.err.find("big.json: outer surface: more than 25000000 pairs of its 100000 subspheres overlap"), std::string::npos)
        << args << ": " << o.err;
    EXPECT_FALSE(fs::exists(dir_ / "out.txt"));
    EXPECT_FALSE(fs::exists(dir_ / "out.off"));
  }
  const Outcome r = run("rho big.json", "0 0 1\n1 0 0\n");
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_EQ(std::count(r.out.begin(), r.out.end(), '\n'), 2);
  // The arrangement clips each sphere against its power neighbours only (~15 here, not 10⁵):
  // the mass properties answer. The union lies between the balls of radius 0.998 and 0.999
  // about O (every ball contains the first, the envelope bounds the second).
  const Outcome p = run("props big.json --json -o p.json");
  ASSERT_EQ(p.code, 0) << p.err;
  const auto j = nlohmann::json::parse(slurp(dir_ / "p.json"));
  EXPECT_GT(double(j["union"]["volume"]), 4.0 / 3.0 * M_PI * std::pow(0.998, 3));
  EXPECT_LT(double(j["union"]["volume"]), 4.0 / 3.0 * M_PI * std::pow(0.999, 3));
  // No cavity: the same body, by two arrangements each converged to 1e-12 of R³ per patch–arc
  // budget; over ~10³ boundary patches their rounding adds up to a few 1e-11.
  EXPECT_NEAR(double(j["volume"]), double(j["union"]["volume"]), 1e-10);
}

TEST_F(Cli, FailedWriteLeavesPreviousFileIntact) {
  ASSERT_EQ(run("generate regular --seed 1 -o ref.json").code, 0);
  const std::string before = slurp(dir_ / "ref.json");
  EXPECT_EQ(run("generate regular --seed 2 --depth 0.95 -o ref.json").code, 2);
  EXPECT_EQ(slurp(dir_ / "ref.json"), before);
  EXPECT_EQ(files_in_dir(), 1u);
}

TEST_F(Cli, ExactProfilePropsMeshAndExportWriteTheirFiles) {
  ASSERT_EQ(run("generate regular --n 80 --radius 0.3 --seed 2 -o p.json").code, 0);
  const Outcome ex = run("profile p.json --exact --json --bins 10");
  ASSERT_EQ(ex.code, 0) << ex.err;
  const auto j = nlohmann::json::parse(ex.out);
  EXPECT_TRUE(j["radial_graph"]);
  for (const char* m : {"solid_angle", "surface"})
    for (const char* k : {"z_mean", "z_median", "z_std", "p", "iso25178", "z_mean_error"}) EXPECT_TRUE(j[m].contains(k)) << m << k;
  EXPECT_EQ(j["solid_angle"]["p"].size(), 10u);
  const Outcome pr = run("props p.json --json --density 2200 --scale 0.0025");
  ASSERT_EQ(pr.code, 0) << pr.err;
  const auto pj = nlohmann::json::parse(pr.out);
  for (const char* k : {"volume", "area", "centroid", "inertia", "principal_moments", "axes", "enveloping_sphere"})
    EXPECT_TRUE(pj.contains(k)) << k;
  EXPECT_NEAR(double(pj["enveloping_sphere"]["mass"]), 2200 * 4.0 / 3.0 * M_PI * std::pow(0.0025, 3), 1e-15);
  for (const char* ext : {"off", "obj", "ply", "stl", "vtp"}) {
    const Outcome m = run(std::string("mesh p.json --tolerance 5e-3 -o m.") + ext);
    EXPECT_EQ(m.code, 0) << ext << m.err;
    EXPECT_NE(m.out.find("closed yes, 2-manifold yes, outward yes, self-intersections none"), std::string::npos) << m.out;
    EXPECT_TRUE(fs::exists(dir_ / (std::string("m.") + ext)));
  }
  for (const char* f : {"xyzr", "liggghts", "yade", "lammps", "deme", "vtp"})
    EXPECT_EQ(run(std::string("export p.json --scale 0.0025 --format ") + f + " -o c." + f).code, 0) << f;
  // Each file holds every subsphere (their bodies read back: ClumpsWrittenForOtherCodesReadBackToTheSameBody).
  const std::size_t n = nlohmann::json::parse(slurp(dir_ / "p.json"))["spheres"].size();
  EXPECT_NE(slurp(dir_ / "c.vtp").find("NumberOfPoints=\"" + std::to_string(n) + "\""), std::string::npos);
  std::size_t rows = 0;
  std::istringstream xyzr(slurp(dir_ / "c.xyzr"));
  for (std::string line; std::getline(xyzr, line);) rows += !line.empty() && line[0] != '#';
  EXPECT_EQ(rows, n);
  EXPECT_TRUE(fs::exists(dir_ / "c.deme.props.txt"));
  // The particle, 5 meshes, 6 exports, DEM-Engine's mass file, and the ready commands: LIGGGHTS
  // .in, Yade .py, LAMMPS .in and .body, DEM-Engine .cpp.
  for (const char* s : {"c.liggghts.in", "c.yade.py", "c.lammps.in", "c.lammps.body", "c.deme.cpp"}) EXPECT_TRUE(fs::exists(dir_ / s)) << s;
  EXPECT_EQ(files_in_dir(), 1u + 5u + 6u + 1u + 5u);
}

TEST_F(Cli, ParticleWithAHoleHasNoOuterSurfaceMeshButAUnionMeshAndMassProperties) {
  // One ball away from O: rays from O miss most directions (no radial graph), so the outer
  // surface cannot be meshed and the depth statistics are refused; its union is the ball itself.
  std::ofstream(dir_ / "hole.json") << R"({"format": "qsphere-particle/1", "enveloping_radius": 1, "spheres": [[0, 0, 0.7, 0.3]]})";
  const Outcome r = run("mesh hole.json --surface outer -o m.off");
  EXPECT_EQ(r.code, 2);
  EXPECT_NE(r.err.find("hole.json: outer surface: cannot mesh"), std::string::npos) << r.err;
  EXPECT_EQ(run("mesh hole.json -o m.xyz").code, 2);
  EXPECT_EQ(files_in_dir(), 1u);
  EXPECT_EQ(run("profile hole.json --exact").code, 2);
  EXPECT_EQ(run("profile hole.json --exact --force").code, 0);
  const Outcome u = run("mesh hole.json -o u.off");
  EXPECT_EQ(u.code, 0) << u.err;
  EXPECT_NE(u.out.find("surface: the union's whole boundary, 1 shells (1 pieces, 0 cavities)"), std::string::npos) << u.out;
  const Outcome p = run("props hole.json --json -o p.json");
  ASSERT_EQ(p.code, 0) << p.err;
  const auto j = nlohmann::json::parse(slurp(dir_ / "p.json"));
  const double ball = 4.0 / 3.0 * 3.141592653589793 * 0.027;
  EXPECT_NEAR(double(j["volume"]), ball, 1e-14);  // the closed form, to the integrator's 1e-12 of R³ and rounding
  EXPECT_EQ(j["solid_from"], "union with cavities filled");
  EXPECT_NEAR(double(j["centroid"][2]), 0.7, 1e-14);
  EXPECT_EQ(run("export hole.json --format lammps -o x.mol").code, 0);
  EXPECT_EQ(run("export hole.json --format xyzr -o x.xyzr").code, 0);
  // Impacts with the solid's mass: the ball's own, 2200 kg/m³ × (4/3)π(0.3 · 2.5 mm)³ (the
  // paper scene), its inertia 2/5 m r² about its centre; and a clump read from an xyzr file.
  const std::string scene = data("scenes/paper.toml");
  const Outcome i = run("impact " + scene + " --particle hole.json --mass solid --impacts 2 -o imp");
  ASSERT_EQ(i.code, 0) << i.err;
  const auto sj = nlohmann::json::parse(slurp(dir_ / "imp" / "summary.json"));
  const double rb = 0.3 * 2.5e-3, m = 2200 * 4.0 / 3.0 * M_PI * rb * rb * rb;
  EXPECT_NEAR(double(sj["scene"]["mass_kg"]), m, 1e-12 * m);
  EXPECT_NEAR(double(sj["scene"]["inertia_kg_m2"][0]), 0.4 * m * rb * rb, 1e-11 * m * rb * rb);
  std::ofstream(dir_ / "dumbbell.xyzr") << "0 0 0 1\n1.5 0 0 0.8\n";
  EXPECT_EQ(run("impact " + scene + " --particle dumbbell.xyzr --mass solid --impacts 2 -o imp2").code, 0);
}

TEST_F(Cli, ImpactsThatReachTheTimeLimitAreNamedBesideTheStatistics) {
  // restitution = 1e-300 puts Tsuji's α within 3e-5 of √5, where the particle sticks: every
  // impact is still creeping off the wall at the default limit, so the summary's statistics
  // (over the impacts that ended) are empty and stderr must say why. Bounded: one calibration.
  std::ofstream(dir_ / "sticky.toml")
      << "[particle]\nfile = \"" << QSPHERE_DATA_DIR
      << "/particles/sphere.json\"\nscale = 2.5e-3\n"
         "[particle.material]\nE = 71e9\nnu = 0.17\ndensity = 2200\n"
         "[wall]\nE = 71e9\nnu = 0.17\n[impacts]\nv0 = 1\ncount = 3\n"
         "[effects]\ndamping = \"viscoelastic\"\nrestitution = 1e-300\n";
  const Outcome r = run("impact sticky.toml -o imp --quiet");
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_NE(r.err.find("3 of 3 impacts reached the time limit"), std::string::npos) << r.err;
  EXPECT_NE(r.err.find("the statistics are over the 0 that ended"), std::string::npos) << r.err;
  EXPECT_EQ(nlohmann::json::parse(slurp(dir_ / "imp" / "summary.json"))["incomplete"], 3);
  // A scene whose impacts all end says nothing of the kind.
  const Outcome fine = run("impact " + std::string(QSPHERE_DATA_DIR) +
                           "/scenes/sphere.toml --impacts 3 -o imp2 --quiet");
  ASSERT_EQ(fine.code, 0) << fine.err;
  EXPECT_EQ(fine.err.find("time limit"), std::string::npos) << fine.err;
}

TEST_F(Cli, OptimizeWritesAReproducibleParticleAndTable1ReadsIt) {
  ASSERT_EQ(run("generate regular --seed 1 -o ref.json").code, 0);
  const std::string cmd = "optimize --reference ref.json --n 40 --seed 3 --rays 20000 --max-evals 1500 --max-seconds 0 ";
  const Outcome a = run(cmd + "-o a.json");
  ASSERT_EQ(a.code, 0) << a.err;
  ASSERT_EQ(run(cmd + "-o b.json").code, 0);
  const auto ja = qsphere::read_particle((dir_ / "a.json").string()), jb = qsphere::read_particle((dir_ / "b.json").string());
  ASSERT_EQ(ja.particle.spheres.size(), 40u);
  for (std::size_t k = 0; k < 40; ++k) {
    EXPECT_EQ(ja.particle.spheres[k].centre, jb.particle.spheres[k].centre) << "same seed, same particle";
    EXPECT_EQ(ja.particle.spheres[k].radius, jb.particle.spheres[k].radius);
  }
  for (const char* k : {"goal", "histogram_error_training_percent", "histogram_error_heldout_percent", "z_max", "z_mean",
                        "z_median", "evaluations", "time_s", "seed", "rng", "bin_edges"})
    EXPECT_TRUE(ja.meta.contains(k)) << k;
  EXPECT_EQ(ja.meta["evaluations"], 1500);
  EXPECT_EQ(ja.meta["rng"], "gsl_rng_mt19937");
  const Outcome t = run("table1 ref.json a.json --format csv");
  ASSERT_EQ(t.code, 0) << t.err;
  EXPECT_NE(t.out.find("reference,ref.json,300,"), std::string::npos) << t.out;
  // The held-out error in the file equals table1's recomputation from the files.
  const std::size_t row = t.out.find("\na,a.json,40,");
  ASSERT_NE(row, std::string::npos);
  std::stringstream cells(t.out.substr(row + 1, t.out.find('\n', row + 1) - row - 1));
  std::string c;
  std::vector<std::string> v;
  while (std::getline(cells, c, ',')) v.push_back(c);
  ASSERT_GE(v.size(), 7u);
  EXPECT_NEAR(std::stod(v[6]), double(ja.meta["histogram_error_heldout_percent"]), 1e-5);
  EXPECT_NEAR(std::stod(v[3]), 100 * double(ja.meta["z_max"]), 1e-5);
}

TEST_F(Cli, OptimizeMatchDepthGivesTodaysBytesForAFixedBudget) {
  // data/golden/: written by the optimiser before the contact goal existed (commit c7ec8ac),
  // N = 40, seed 1, 3000 evaluations, one thread. Every number must be the same, bit for bit.
  const std::string ref = data("particles/reference.json");
  const nlohmann::json golden =
      nlohmann::json::parse(slurp(fs::path(QSPHERE_DATA_DIR) / "golden/optimize_depth_n40_seed1_evals3000.json"));
  for (const std::string match : {"", " --match depth"}) {
    const Outcome r = run("--threads 1 optimize --reference " + ref + " --n 40 --seed 1 --max-evals 3000 --max-seconds 0" + match +
                          " -o out.json");
    ASSERT_EQ(r.code, 0) << r.err;
    EXPECT_EQ(without_run_fields(dir_ / "out.json"), golden) << match;
  }
}

TEST_F(Cli, OptimizeContactGoalRecordsBothTermsAndRefusesMeaninglessFlags) {
  const std::string ref = data("particles/reference.json");
  const std::string scene = data("scenes/paper.toml");
  const Outcome no_scene = run("optimize --reference " + ref + " --n 40 --max-evals 10 --match contact -o x.json");
  EXPECT_EQ(no_scene.code, 2);
  EXPECT_NE(no_scene.err.find("needs an impact scene"), std::string::npos) << no_scene.err;
  const Outcome weight = run("optimize --reference " + ref + " --n 40 --max-evals 10 --match contact --contact-weight 3 --scene " +
                             scene + " -o x.json");
  EXPECT_EQ(weight.code, 2);
  EXPECT_NE(weight.err.find("only with --match both"), std::string::npos) << weight.err;
  const Outcome depth_scene = run("optimize --reference " + ref + " --n 40 --max-evals 10 --scene " + scene + " -o x.json");
  EXPECT_EQ(depth_scene.code, 2);
  // A solid mass model changes with every trial: refused, naming the scene's key.
  std::ofstream(dir_ / "solid.toml") << std::regex_replace(slurp(scene), std::regex("mass = \"enveloping-sphere\""), "mass = \"solid\"");
  const Outcome solid = run("optimize --reference " + ref + " --n 40 --max-evals 10 --match contact --scene solid.toml -o x.json");
  EXPECT_EQ(solid.code, 2);
  EXPECT_NE(solid.err.find("particle.mass"), std::string::npos) << solid.err;
  EXPECT_FALSE(fs::exists(dir_ / "x.json"));
  // A run: both terms, held out and on the training directions, and the scene in meta.
  const Outcome r = run("--threads 1 optimize --reference " + ref + " --n 40 --seed 3 --max-evals 400 --max-seconds 0 --rays 20000 "
                        "--match both --contact-weight 2 --contact-directions 20000 --scene " + scene + " -o both.json");
  ASSERT_EQ(r.code, 0) << r.err;
  const auto meta = nlohmann::json::parse(slurp(dir_ / "both.json"))["meta"];
  EXPECT_EQ(meta["match"], "both");
  EXPECT_EQ(meta["parameters"]["contact_weight"], 2.0);
  EXPECT_EQ(meta["scene"], scene);
  const auto& c = meta["contact"];
  for (const char* k : {"goal_training", "goal_heldout", "f_max_mean", "t_contact_mean", "multi_contact_probability", "ks_f_max"})
    EXPECT_TRUE(c.contains(k)) << k;
  // The goal the search reports is g_depth + W g_contact of its training rays and directions.
  EXPECT_NEAR(double(meta["goal"]), double(meta["histogram_error_training_percent"]) / 100 + 2 * double(c["goal_training"]), 1e-12);
  EXPECT_LT(std::abs(double(c["goal_heldout"]) - double(c["goal_training"])), 0.05) << "training and held-out contact goals agree";
  // The same budget gives the same bytes.
  ASSERT_EQ(run("--threads 2 optimize --reference " + ref + " --n 40 --seed 3 --max-evals 400 --max-seconds 0 --rays 20000 "
                "--match both --contact-weight 2 --contact-directions 20000 --scene " + scene + " -o again.json").code, 0);
  EXPECT_EQ(without_run_fields(dir_ / "again.json"), without_run_fields(dir_ / "both.json"));
}

TEST_F(Cli, GlobalOptionsAreAcceptedAfterTheSubcommand) {
  const std::string scene = data("scenes/paper.toml");
  const std::string ref = data("particles/reference.json");
  ok("impact " + scene + " --particle " + ref + " --impacts 20 --threads 1 -o late");
  ok("--threads 1 impact " + scene + " --particle " + ref + " --impacts 20 -o early");
  EXPECT_EQ(slurp(dir_ / "late/impacts.csv"), slurp(dir_ / "early/impacts.csv"));
  EXPECT_EQ(nlohmann::json::parse(slurp(dir_ / "late/summary.json"))["run"]["threads"], 1);
  const Outcome quiet = run("rho " + ref + " --quiet", "0 0 1\n");
  EXPECT_EQ(quiet.code, 0) << quiet.err;
}

TEST_F(Cli, RangeErrorsReadAsRules) {
  const std::string ref = data("particles/reference.json");
  const std::pair<std::string, std::string> cases[] = {
      {"profile " + ref + " --rays 0", "--rays: must be an integer from 1 to 1000000000, got 0"},
      {"profile " + ref + " --bins 0", "--bins: must be an integer from 1 to 100000, got 0"},
      {"profile " + ref + " --rays 2.5", "--rays: must be an integer from 1 to 1000000000, got 2.5"},
      {"optimize --reference " + ref + " --n 0 -o x.json", "--n: must be an integer from 4 to 100000, got 0"},
      {"mesh " + ref + " --tolerance 1 -o x.ply", "--tolerance: must be a number from 1e-05 to 0.1, got 1"},
      {"props " + ref + " --density -2", "--density: must be a number > 0, got -2"},
      {"--threads -1 props " + ref, "--threads: must be an integer from 0 to 4096, got -1"}};
  for (const auto& [args, message] : cases) {
    const Outcome r = run(args);
    EXPECT_EQ(r.code, 2) << args;
    EXPECT_NE(r.err.find(message), std::string::npos) << args << "\n" << r.err;
    EXPECT_EQ(r.err.find("17976931348623157"), std::string::npos) << r.err;
  }
  EXPECT_FALSE(fs::exists(dir_ / "x.json"));
  EXPECT_FALSE(fs::exists(dir_ / "x.ply"));
}

TEST_F(Cli, SampledProfileRefusesRaysBeyondItsLimitBeforeAllocating) {
  // 1e11 rays would need 800 GB for the depths the median keeps: refused at once, the limit named.
  const std::string ref = data("particles/reference.json");
  const Outcome r = run("profile " + ref + " --rays 100000000000");
  EXPECT_EQ(r.code, 2);
  EXPECT_NE(r.err.find("1000000000"), std::string::npos) << r.err;
  EXPECT_EQ(r.err.find("bad_alloc"), std::string::npos) << r.err;
}

TEST_F(Cli, PropsWritesToOutputFileAsToStdout) {
  const std::string ref = data("particles/reference.json");
  for (const std::string json : {"", " --json"}) {
    const Outcome printed = run("props " + ref + json);
    ASSERT_EQ(printed.code, 0) << printed.err;
    const Outcome written = run("props " + ref + json + " -o props.txt");
    ASSERT_EQ(written.code, 0) << written.err;
    EXPECT_EQ(written.out, "");
    EXPECT_EQ(slurp(dir_ / "props.txt"), printed.out) << json;
  }
}

TEST_F(Cli, ProfileTakesTheMeasuresItsHelpNamesAndRefusesOthers) {
  ASSERT_EQ(run("generate regular --n 40 --seed 1 -o p.json").code, 0);
  const Outcome h = run("profile --help");
  ASSERT_EQ(h.code, 0);
  const std::size_t open = h.out.find("--measure TEXT:{"), close = h.out.find('}', open);
  ASSERT_NE(open, std::string::npos) << h.out;
  std::istringstream names(h.out.substr(open + 16, close - open - 16));
  std::vector<std::string> measures;
  for (std::string m; std::getline(names, m, ',');) measures.push_back(m);
  ASSERT_GE(measures.size(), 2u);
  EXPECT_EQ(measures[0], "uniform");
  EXPECT_EQ(measures[1], "paper-angles");
  std::map<std::string, double> mean;
  for (const auto& m : measures) {
    const Outcome r = run("profile p.json --rays 20000 --json --measure " + m);
    ASSERT_EQ(r.code, 0) << m << r.err;
    mean[m] = nlohmann::json::parse(r.out)["z_mean"];
  }
  EXPECT_NE(mean["uniform"], mean["paper-angles"]) << "the two measures weight directions differently";
  // A former name (docs/vocabulary.md) is the same measure.
  if (mean.count("solid-angle")) {
    EXPECT_EQ(mean["solid-angle"], mean["uniform"]);
  }
  const Outcome bad = run("profile p.json --rays 20000 --measure solid");
  EXPECT_EQ(bad.code, 2);
  EXPECT_NE(bad.err.find("--measure"), std::string::npos) << bad.err;
}

TEST_F(Cli, ImpactIsByteIdenticalAtAnyThreadCount) {
  const std::string scene = data("scenes/paper.toml");
  ASSERT_EQ(run("--threads 1 impact '" + scene + "' --impacts 300 --seed 5 -o one").code, 0);
  const Outcome r = run("--threads 2 impact '" + scene + "' --impacts 300 --seed 5 -o two");
  ASSERT_EQ(r.code, 0) << r.err;
  const std::string csv = slurp(dir_ / "one/impacts.csv");
  EXPECT_EQ(csv, slurp(dir_ / "two/impacts.csv"));
  auto s1 = nlohmann::json::parse(slurp(dir_ / "one/summary.json")), s2 = nlohmann::json::parse(slurp(dir_ / "two/summary.json"));
  EXPECT_EQ(s1["run"]["threads"], 1);
  EXPECT_EQ(s2["run"]["threads"], 2);
  s1.erase("run");
  s2.erase("run");
  EXPECT_EQ(s1, s2);  // all but the wall time and thread count
  EXPECT_EQ(s1["seed"], 5);
  // The fixed columns, one row per impact, and the summary's mean recomputed from the rows.
  EXPECT_EQ(csv.rfind("index,qw,qx,qy,qz,contacts_max,contacts_distinct,f_max,t_contact,t_in_contact,contact_phases,"
                      "vx,vy,vz,wx,wy,wz,restitution,rotational_energy_fraction,energy_error,steps", 0), 0u);
  const auto table = csv_rows(csv);
  double sum = 0;
  for (std::size_t i = 1; i < table.size(); ++i) sum += std::stod(table[i].at(7));
  const double rows = double(table.size() - 1);
  EXPECT_EQ(rows, 300);
  // Shortest round-trip numbers: the mean from the file equals the summary's to rounding.
  EXPECT_NEAR(sum / rows, double(s1["statistics"]["f_max"]["mean"]), 1e-12 * sum / rows);
}

TEST_F(Cli, ImpactBadSceneNamesKeyAndWritesNothing) {
  struct Case {
    std::string file, expect;
  };
  for (const Case& c : {Case{"scene_unknown_key.toml", "effects.dampning (line 15): unknown key"},
                        Case{"scene_bad_poisson.toml", "wall.nu (line 11): Poisson's ratio must be in (-1, 0.5)"}}) {
    const Outcome r = run("impact '" + invalid(c.file) + "' -o out");
    EXPECT_EQ(r.code, 2) << c.file;
    EXPECT_NE(r.err.find(c.file), std::string::npos) << r.err;
    EXPECT_NE(r.err.find(c.expect), std::string::npos) << r.err;
    EXPECT_FALSE(fs::exists(dir_ / "out"));
  }
}

TEST_F(Cli, ReproduceRefusesScenesItCannotVary) {
  // The study varies the orientation sampling and the mass model itself: a scene that fixes
  // either is refused before anything runs, naming the file and the key.
  const std::string base = slurp(fs::path(QSPHERE_DATA_DIR) / "scenes/paper.toml");
  auto edited = [&](const std::vector<std::pair<std::string, std::string>>& edits) {
    std::string t = base;
    for (const auto& [from, to] : edits) {
      const auto i = t.find(from);
      EXPECT_NE(i, std::string::npos) << from;
      if (i != std::string::npos) t.replace(i, from.size(), to);
    }
    return t;
  };
  std::ofstream(dir_ / "qs.csv") << "qw,qx,qy,qz\n1,0,0,0\n";
  std::ofstream(dir_ / "file.toml") << edited(
      {{"orientation = \"paper-angles\"", "orientation_file = \"qs.csv\""}, {"count = 10000", ""}, {"seed = 1", ""}});
  std::ofstream(dir_ / "given.toml") << edited(
      {{"mass = \"enveloping-sphere\"", "mass = \"given\"\nmass_kg = 1e-4\ninertia = [1e-10, 1e-10, 1e-10]"}, {"density = 2200", ""}});
  const Outcome f = run("reproduce --scene file.toml -o study");
  EXPECT_EQ(f.code, 2) << f.err;
  EXPECT_NE(f.err.find("file.toml"), std::string::npos) << f.err;
  EXPECT_NE(f.err.find("impacts.orientation_file"), std::string::npos) << f.err;
  const Outcome g = run("reproduce --scene given.toml -o study");
  EXPECT_EQ(g.code, 2) << g.err;
  EXPECT_NE(g.err.find("particle.mass"), std::string::npos) << g.err;
  EXPECT_FALSE(fs::exists(dir_ / "study"));
}

TEST_F(Cli, SupportOfAParticleWhoseMomentsNeedMoreThanDoubleEnds) {
  // data/hard/support_quadrature_below_rounding.json once looped: the per-arc error budget of
  // the F_max² moment lay below its rounding. It ends, exact values agree with the lattice.
  const std::string scene = data("scenes/paper.toml");
  const std::string p = data("hard/support_quadrature_below_rounding.json");
  ok("--threads 1 support '" + p + "' --scene '" + scene + "' --json -o s.json");
  ok("--threads 1 support '" + p + "' --scene '" + scene + "' --normals 200000 --json -o n.json");
  const auto j = nlohmann::json::parse(slurp(dir_ / "s.json")), k = nlohmann::json::parse(slurp(dir_ / "n.json"));
  double prob = 0;
  for (const auto& w : j["owners"]) prob += double(w["probability"]);
  EXPECT_NEAR(prob, 1.0, 1e-10);  // the support's tolerance
  // Sampled on 2·10⁵ lattice normals: the mean to the lattice's accuracy (as for the test below).
  EXPECT_NEAR(double(j["predicted"]["f_max_mean"]), double(k["predicted"]["f_max_mean"]), 1e-3);
  EXPECT_NEAR(double(j["predicted"]["f_max_std"]), double(k["predicted"]["f_max_std"]), 1e-2);
}

TEST_F(Cli, ExactCommandsRefuseParticlesWithOOnASubspheresSurfaceAndAnswerWhenAnotherCoversO) {
  // O on the only subsphere's surface, and two balls touching at O, with no ball containing O: rays
  // from O leave the particle at O, so there is no closed radial graph. These once graded meridian pieces towards O forever
  // (GBs within seconds); now each exact command refuses at once with the reason.
  std::ofstream(dir_ / "surface.json") << R"({"format": "qsphere-particle/1", "enveloping_radius": 1, "spheres": [[0.5, 0, 0, 0.5]]})";
  std::ofstream(dir_ / "touch.json")
      << R"({"format": "qsphere-particle/1", "enveloping_radius": 1, "spheres": [[0.5, 0, 0, 0.5], [-0.5, 0, 0, 0.5]]})";
  for (const char* p : {"surface.json", "touch.json"})
    for (const std::string cmd : {"profile --exact ", "mesh --surface outer -o m.ply ", "optimize --n 20 --max-evals 50 --max-seconds 0 -o o.json --reference "}) {
      const Outcome r = run(cmd + p);
      EXPECT_EQ(r.code, 2) << cmd << p << "\n" << r.err;
      EXPECT_NE(r.err.find("spheres[0]'s surface passes through O"), std::string::npos) << cmd << p << "\n" << r.err;
      EXPECT_FALSE(fs::exists(dir_ / "m.ply") || fs::exists(dir_ / "o.json"));
    }
  // Six balls on the axes, those on x through O, the others containing it: exact values, which
  // agree with 10⁶ lattice rays (the lattice's error on the mean is ~1e-6 here).
  std::ofstream(dir_ / "axes.json") << R"({"format": "qsphere-particle/1", "enveloping_radius": 1, "spheres": [[0.5, 0, 0, 0.5], [-0.5, 0, 0, 0.5],
      [0, 0.45, 0, 0.55], [0, -0.45, 0, 0.55], [0, 0, 0.45, 0.55], [0, 0, -0.45, 0.55]]})";
  const Outcome e = run("profile axes.json --exact --json -o e.json");
  ASSERT_EQ(e.code, 0) << e.err;
  const Outcome m = run("profile axes.json --rays 1000000 --json -o s.json");
  ASSERT_EQ(m.code, 0) << m.err;
  const auto je = nlohmann::json::parse(slurp(dir_ / "e.json")), js = nlohmann::json::parse(slurp(dir_ / "s.json"));
  EXPECT_NEAR(double(je["solid_angle"]["z_mean"]), double(js["z_mean"]), 1e-5);
  EXPECT_EQ(run("props axes.json").code, 0);
  // The union does not care where O is: props measures both (one ball, two tangent balls).
  const Outcome one = run("props surface.json --json -o one.json");
  ASSERT_EQ(one.code, 0) << one.err;
  EXPECT_NEAR(double(nlohmann::json::parse(slurp(dir_ / "one.json"))["volume"]), 4.0 / 3.0 * 3.141592653589793 * 0.125, 1e-13);
  EXPECT_EQ(run("props touch.json").code, 0);
}

TEST_F(Cli, SupportJsonHasTheOwnersDepthsAndPredictions) {
  const std::string scene = data("scenes/paper.toml");
  ASSERT_EQ(run("generate regular --n 120 --radius 0.3 --depth 0.05 --seed 2 -o p.json").code, 0);
  const Outcome r = run("support p.json --scene '" + scene + "' --json -o s.json");
  ASSERT_EQ(r.code, 0) << r.err;
  const auto j = nlohmann::json::parse(slurp(dir_ / "s.json"));
  EXPECT_EQ(j["format"], "qsphere-support/1");
  EXPECT_EQ(j["measure"], "paper-angles") << "the scene's orientation sampling by default";
  double omega = 0, prob = 0;
  for (const auto& w : j["owners"]) {
    omega += double(w["solid_angle"]);
    prob += double(w["probability"]);
    EXPECT_LT(int(w["index"]), 120);
  }
  EXPECT_EQ(j["hull_subspheres"], j["owners"].size());
  EXPECT_NEAR(omega, 4 * M_PI, 1e-12);
  EXPECT_NEAR(prob, 1.0, 1e-12);
  for (const char* k : {"mean", "median", "max", "histogram"}) EXPECT_TRUE(j["support_depth"].contains(k)) << k;
  for (const char* k : {"f_max_mean", "f_max_std", "t_contact_mean", "t_contact_std", "f_max_histogram", "multi_contact_probability"})
    EXPECT_TRUE(j["predicted"].contains(k)) << k;
  EXPECT_GT(double(j["predicted"]["f_max_mean"]), 0);
  EXPECT_EQ(j["scene"]["mass_model"], "enveloping-sphere");
  // Sampled on the lattice: the same owners, probabilities to the lattice's accuracy.
  const Outcome s = run("support p.json --scene '" + scene + "' --normals 200000 --json -o n.json");
  ASSERT_EQ(s.code, 0) << s.err;
  const auto n = nlohmann::json::parse(slurp(dir_ / "n.json"));
  EXPECT_EQ(n["method"], "sampled");
  EXPECT_NEAR(double(n["predicted"]["f_max_mean"]), double(j["predicted"]["f_max_mean"]), 1e-3);
  // A human table, and bad input named with exit 2.
  const Outcome h = run("support p.json --scene '" + scene + "' --measure uniform");
  EXPECT_EQ(h.code, 0);
  EXPECT_NE(h.out.find("owners"), std::string::npos);
  const Outcome bad = run("support p.json --scene missing.toml");
  EXPECT_EQ(bad.code, 2);
  EXPECT_NE(bad.err.find("missing.toml"), std::string::npos) << bad.err;
}

TEST_F(Cli, ClumpsWrittenForOtherCodesReadBackToTheSameBody) {
  // Every exported format read back: the same solid and union (exact both ways; the files carry
  // 17 digits, and a move or rotation of the frame changes the integrals' rounding only: 1e-11).
  ASSERT_EQ(run("generate regular --n 120 --radius 0.3 --depth 0.05 --seed 4 -o p.json").code, 0);
  ASSERT_EQ(run("props p.json --json -o p.props.json").code, 0);
  const auto want = nlohmann::json::parse(slurp(dir_ / "p.props.json"));
  const double V = want["volume"], U = want["union"]["volume"];
  struct Case {
    const char *format, *file, *input;
  };
  for (const Case& c : {Case{"xyzr", "c.xyzr", ""}, Case{"liggghts", "c.lig", " --input-format liggghts"},
                        Case{"yade", "c.yade.txt", " --input-format yade"}, Case{"lammps", "c.mol", ""},
                        Case{"deme", "c.csv", ""}}) {
    SCOPED_TRACE(c.format);
    ASSERT_EQ(run(std::string("export p.json --format ") + c.format + " -o " + c.file).code, 0);
    const Outcome r = run(std::string("props ") + c.file + c.input + " --json");
    ASSERT_EQ(r.code, 0) << r.err;
    const auto j = nlohmann::json::parse(r.out);
    EXPECT_NEAR(double(j["volume"]), V, 1e-11 * V);
    EXPECT_NEAR(double(j["union"]["volume"]), U, 1e-11 * U);
    EXPECT_EQ(j["pieces"].get<int>(), 1);
    EXPECT_EQ(j["cavities"].size(), 1u);
  }
}

TEST_F(Cli, YadeFileWithTwoClumpsGivesTwoResultsAndMeshNeedsAClumpId) {
  std::ofstream(dir_ / "two.txt") << "#format x_y_z_r_clumpId\n0 0 0 1 3\n1 0 0 1 3\n10 0 0 0.5 8\n";
  const Outcome r = run("props two.txt --input-format yade --json");
  ASSERT_EQ(r.code, 0) << r.err;
  const auto j = nlohmann::json::parse(r.out);
  EXPECT_EQ(j["format"], "qsphere-props-set/1");
  ASSERT_EQ(j["clumps"].size(), 2u);
  EXPECT_EQ(j["clumps"][0]["clump"], "3");
  // Two unit balls 1 apart: 2·(4/3)π − the lens of two caps of height 1/2, 2·π h²(3 − h)/3.
  const double lens = 2 * M_PI * 0.25 * 2.5 / 3;
  EXPECT_NEAR(double(j["clumps"][0]["volume"]), 8 * M_PI / 3 - lens, 1e-12);
  EXPECT_NEAR(double(j["clumps"][1]["volume"]), M_PI / 6, 1e-13);
  // O at each clump's box centre: clump 3's is (0.5, 0, 0) in the file's frame; the centroid is
  // reported in the file's frame, midway between the two balls.
  EXPECT_NEAR(double(j["clumps"][0]["file_origin"][0]), 0.5, 1e-15);
  EXPECT_NEAR(double(j["clumps"][0]["centroid"][0]), 0.5, 1e-13);
  EXPECT_NEAR(double(j["clumps"][1]["centroid"][0]), 10.0, 1e-13);
  const Outcome m = run("mesh two.txt --input-format yade -o m.off");
  EXPECT_EQ(m.code, 2);
  EXPECT_NE(m.err.find("two.txt: holds 2 clumps: choose one with --clump ID"), std::string::npos) << m.err;
  EXPECT_EQ(run("mesh two.txt --input-format yade --clump 8 -o m.off").code, 0);
  EXPECT_EQ(run("props two.txt --input-format yade --clump 9").code, 2);
}

TEST_F(Cli, MalformedClumpFilesExitTwoNamingTheLineAndWriteNothing) {
  std::ofstream(dir_ / "bad.xyzr") << "0 0 0 1\n1 2\n";
  std::ofstream(dir_ / "bad.csv") << "x,y,z,r,mass\n0,0,0,1,2\n";
  std::ofstream(dir_ / "bad.mol") << "t\n1 atoms\n\nCoords\n\n1 0 0 0\n";
  std::ofstream(dir_ / "bad.dat") << "0 0 0 1\n0 0\n";  // an unknown extension: read as x y z r
  struct Case {
    std::string args, want;
  };
  for (const Case& c : {Case{"props bad.xyzr -o out.txt", "bad.xyzr: line 2: expected 4 numbers x y z r, found 2 fields"},
                        Case{"mesh bad.csv -o out.off", "bad.csv: line 1: unknown column 'mass'"},
                        Case{"export bad.mol --format xyzr -o out.xyzr", "bad.mol: Diameters: missing section"},
                        Case{"props bad.dat", "bad.dat: line 2: expected 4 numbers x y z r, found 2 fields"},
                        Case{"props bad.xyzr --input-format yade", "bad.xyzr: line 1: expected 5 fields x y z r clumpId"}}) {
    const Outcome r = run(c.args);
    EXPECT_EQ(r.code, 2) << c.args;
    EXPECT_NE(r.err.find(c.want), std::string::npos) << c.args << ": " << r.err;
  }
  EXPECT_EQ(files_in_dir(), 4u);
}
