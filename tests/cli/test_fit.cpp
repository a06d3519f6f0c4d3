// `qsphere fit` as a user meets it: a mesh file another tool could have written, the particle in
// the mesh's frame that the other commands read, the record's errors against an independent
// sampling, the same bytes from the same options, and refusals that name the file and the rule
// with nothing written. The mesh's unit. Thread-safety: each test has its own scratch folder.
#include <gtest/gtest.h>

#include <cmath>
#include <fstream>
#include <nlohmann/json.hpp>

#include "cli_fixture.hpp"

namespace {

// Its own suite: the fixture of cli_fixture.hpp is per translation unit.
class FitCli : public Cli {};

// The cube [9, 11] × [−6, −4] × [2, 4] as an OFF file of quads (far from the origin).
void write_cube(const fs::path& p) {
  std::ofstream o(p);
  o << "OFF\n8 6 0\n";
  for (int i = 0; i < 8; ++i) o << (i & 1 ? 11 : 9) << ' ' << (i & 2 ? -4 : -6) << ' ' << (i & 4 ? 4 : 2) << '\n';
  o << "4 0 2 3 1\n4 4 5 7 6\n4 0 1 5 4\n4 2 6 7 3\n4 1 3 7 5\n4 0 4 6 2\n";
}

}  // namespace

TEST_F(FitCli, WritesAParticleInTheMeshsFrameWithErrorsASamplingConfirms) {
  write_cube(dir_ / "cube.off");
  ok("fit cube.off -o p.json --n 2 --evals-per-n 150 --candidates 300 --record r.json --curve c.csv");
  const auto p = nlohmann::json::parse(slurp(dir_ / "p.json"));
  const auto r = nlohmann::json::parse(slurp(dir_ / "r.json"));
  EXPECT_EQ(r["format"], "qsphere-fit/1");
  EXPECT_EQ(r["n"], 2);
  EXPECT_EQ(p["spheres"].size(), 2u);
  // O at the cube's centroid, given in the mesh's frame.
  const auto& o = p["meta"]["file_origin"];
  EXPECT_NEAR(o[0].get<double>(), 10, 1e-12);
  EXPECT_NEAR(o[1].get<double>(), -5, 1e-12);
  EXPECT_NEAR(o[2].get<double>(), 3, 1e-12);
  // The parts add up: |U △ M| = |U \ M| + |M \ U|, |U ∩ M| + |M \ U| = |M|.
  const auto& e = r["errors"];
  EXPECT_NEAR(e["symmetric_difference"].get<double>(), e["union_only"].get<double>() + e["solid_only"].get<double>(), 1e-12);
  EXPECT_NEAR(e["common"].get<double>() + e["solid_only"].get<double>(), 1.0, 1e-12);
  // Independently: a midpoint sampling of the cube's box and beyond on a 120³ grid (h = 1/30;
  // the error of ~√(boundary cells)·h³ ≈ 1e-4 of |M| = 8, so 2e-3 is ample and catches any
  // misplaced ball or frame).
  const double h = 4.0 / 120;
  double sym = 0, out_of_m = 0, off_u = 0;  // sampled sup over U of d(·, M), over M of d(·, U)
  for (int i = 0; i < 120; ++i)
    for (int j = 0; j < 120; ++j)
      for (int k = 0; k < 120; ++k) {
        const double x = 8 + (i + 0.5) * h, y = -7 + (j + 0.5) * h, z = 1 + (k + 0.5) * h;
        const bool in_m = x > 9 && x < 11 && y > -6 && y < -4 && z > 2 && z < 4;
        bool in_u = false;
        double reach = INFINITY;
        for (const auto& s : p["spheres"]) {
          const double dx = x - 10 - s[0].get<double>(), dy = y + 5 - s[1].get<double>(), dz = z - 3 - s[2].get<double>();
          in_u = in_u || dx * dx + dy * dy + dz * dz <= s[3].get<double>() * s[3].get<double>();
          reach = std::min(reach, std::sqrt(dx * dx + dy * dy + dz * dz) - s[3].get<double>());
        }
        sym += in_m != in_u;
        if (in_m) off_u = std::max(off_u, reach);
        const double ox = std::max({9 - x, x - 11, 0.0}), oy = std::max({-6 - y, y + 4, 0.0}), oz = std::max({2 - z, z - 4, 0.0});
        if (in_u) out_of_m = std::max(out_of_m, std::sqrt(ox * ox + oy * oy + oz * oz));
      }
  EXPECT_NEAR(sym * h * h * h / 8, e["symmetric_difference"].get<double>(), 2e-3);
  // The Hausdorff brackets hold the sampled maxima (the sampling's own maxima lie below the
  // suprema), and their lower values are attained: within a grid step of the sampled ones.
  const auto& d = r["distances"];
  EXPECT_LE(out_of_m, d["union_to_solid"]["upper"].get<double>());
  EXPECT_LE(off_u, d["solid_to_union"]["upper"].get<double>());
  EXPECT_NEAR(off_u, d["solid_to_union"]["lower"].get<double>(), std::sqrt(3.0) * h);
  EXPECT_NEAR(out_of_m, d["union_to_solid"]["lower"].get<double>(), std::sqrt(3.0) * h);
  const double r_eq = std::cbrt(3 * 8 / (4 * M_PI));
  EXPECT_NEAR(e["hausdorff_solid_to_union"]["value"].get<double>() * r_eq, d["solid_to_union"]["lower"].get<double>(), 1e-12);
  EXPECT_LE(e["surface_within"]["fraction"].get<double>() + e["surface_within"]["undecided"].get<double>(), 1 + 1e-12);
  // The curve, and the other commands read the particle (props in the mesh's frame).
  const auto rows = csv_rows(slurp(dir_ / "c.csv"));
  ASSERT_EQ(rows.size(), 2u);
  EXPECT_EQ(rows[0][0], "n");
  EXPECT_EQ(rows[1][0], "2");
  const auto props = nlohmann::json::parse(ok("props p.json --json").out);
  EXPECT_NEAR(props["union"]["centroid"][0].get<double>(), 10, 0.05) << "the union's centroid in the mesh's frame";
}

TEST_F(FitCli, AGrainInMillimetresGetsItsOwnEnvelopingRadius) {
  // A 2 mm cube in metres: the particle's R is its balls' reach (~1.7e-3), not a default of 1.
  std::ofstream o(dir_ / "mm.off");
  o << "OFF\n8 6 0\n";
  for (int i = 0; i < 8; ++i) o << (i & 1 ? 0.002 : 0) << ' ' << (i & 2 ? 0.002 : 0) << ' ' << (i & 4 ? 0.002 : 0) << '\n';
  o << "4 0 2 3 1\n4 4 5 7 6\n4 0 1 5 4\n4 2 6 7 3\n4 1 3 7 5\n4 0 4 6 2\n";
  o.close();
  ok("fit mm.off -o p.json --n 1 --evals-per-n 80 --candidates 200 --record r.json");
  const auto p = nlohmann::json::parse(slurp(dir_ / "p.json"));
  const double R = p["enveloping_radius"].get<double>();
  const auto& s = p["spheres"][0];
  const double reach = std::hypot(s[0].get<double>(), s[1].get<double>(), s[2].get<double>()) + s[3].get<double>();
  EXPECT_NEAR(R, reach, 1e-15);
  EXPECT_LT(R, 3e-3);
  EXPECT_LT(nlohmann::json::parse(slurp(dir_ / "r.json"))["errors"]["symmetric_difference"].get<double>(), 0.6);
}

TEST_F(FitCli, GivesTheSameBytesForTheSameOptions) {
  write_cube(dir_ / "cube.off");
  ok("fit cube.off -o a.json --n 3 --evals-per-n 60 --candidates 200 --record ra.json");
  ok("--threads 1 fit cube.off -o b.json --n 3 --evals-per-n 60 --candidates 200 --record rb.json");
  EXPECT_EQ(slurp(dir_ / "a.json"), slurp(dir_ / "b.json")) << "the same particle at any thread count";
  EXPECT_EQ(slurp(dir_ / "ra.json"), slurp(dir_ / "rb.json"));
}

TEST_F(FitCli, RefusesWhatCannotBeASolidAndWritesNothing) {
  std::ofstream(dir_ / "open.off") << "OFF\n4 3 0\n0 0 0\n1 0 0\n0 1 0\n0 0 1\n3 0 2 1\n3 0 1 3\n3 0 3 2\n";
  Outcome r = run("fit open.off -o p.json --n 2");
  EXPECT_EQ(r.code, 2);
  EXPECT_NE(r.err.find("open.off: face 0 (line 7): open surface"), std::string::npos) << r.err;
  EXPECT_FALSE(fs::exists(dir_ / "p.json"));
  write_cube(dir_ / "cube.off");
  r = run("fit cube.off -o p.json");
  EXPECT_EQ(r.code, 2);
  EXPECT_NE(r.err.find("--n: give a number of spheres (--n) or a target (--target)"), std::string::npos) << r.err;
  r = run("fit cube.3ds -o p.json --n 2");
  EXPECT_EQ(r.code, 2);
  EXPECT_NE(r.err.find("cube.3ds: not a shape file"), std::string::npos) << r.err;
  EXPECT_FALSE(fs::exists(dir_ / "p.json"));
  r = run("fit cube.off -o p.json --n 2 --voxel-size 0.1");
  EXPECT_EQ(r.code, 2);
  EXPECT_NE(r.err.find("--voxel-size: is for voxel images"), std::string::npos) << r.err;
  EXPECT_FALSE(fs::exists(dir_ / "p.json"));
}

namespace {

// A NRRD file (raw bytes) of an nx × ny × nz block of solid voxels inside one empty voxel each
// side, with the sides `h` and the first voxel's centre at `origin` (the header's words).
void write_block_nrrd(const fs::path& p, int nx, int ny, int nz, const std::string& extra, bool truncate = false) {
  std::ofstream o(p, std::ios::binary);
  o << "NRRD0004\ntype: uint8\ndimension: 3\nsizes: " << nx + 2 << ' ' << ny + 2 << ' ' << nz + 2 << "\nencoding: raw\n" << extra << "\n";
  std::string data;
  for (int k = 0; k < nz + 2; ++k)
    for (int j = 0; j < ny + 2; ++j)
      for (int i = 0; i < nx + 2; ++i) data += char(i >= 1 && i <= nx && j >= 1 && j <= ny && k >= 1 && k <= nz ? 1 : 0);
  if (truncate) data.pop_back();
  o << data;
}

}  // namespace

TEST_F(FitCli, FitsAVoxelImageInItsFramesAndUnits) {
  // A 6 × 4 × 2 block of voxels 0.5 × 0.5 × 1 mm: the solid is the box [1.25, 4.25] × [−2.25, −0.25]
  // × [10.5, 12.5] (the first voxel's centre at the space origin (1, −2.5, 10)), volume 12 exactly.
  write_block_nrrd(dir_ / "block.nrrd", 6, 4, 2, "spacings: 0.5 0.5 1\nspace origin: (1,-2.5,10)\nspace units: \"mm\" \"mm\" \"mm\"\n");
  ok("fit block.nrrd -o p.json --n 2 --evals-per-n 100 --candidates 200 --record r.json");
  const auto p = nlohmann::json::parse(slurp(dir_ / "p.json"));
  const auto r = nlohmann::json::parse(slurp(dir_ / "r.json"));
  EXPECT_NEAR(r["solid"]["volume"].get<double>(), 12, 1e-12);
  EXPECT_NEAR(r["solid"]["centroid"][0].get<double>(), 2.75, 1e-12);
  EXPECT_NEAR(r["solid"]["centroid"][1].get<double>(), -1.25, 1e-12);
  EXPECT_NEAR(r["solid"]["centroid"][2].get<double>(), 11.5, 1e-12);
  EXPECT_EQ(r["voxels"]["solid_voxels"], 48);
  EXPECT_EQ(r["voxels"]["unit"], "mm");
  EXPECT_EQ(r["voxels"]["spacing_from"], "file");
  EXPECT_NEAR(p["meta"]["file_origin"][2].get<double>(), 11.5, 1e-12);
  // Two balls in a 3 × 2 × 2 box: less than a third of it is missed, and the parts add up.
  const auto& e = r["errors"];
  EXPECT_LT(e["symmetric_difference"].get<double>(), 0.5);
  EXPECT_NEAR(e["common"].get<double>() + e["solid_only"].get<double>(), 1.0, 1e-12);
  // The same file with its voxel size given again (agreeing) gives the same bytes; a
  // contradicting size, a .npy without one, and a truncated file are refused, nothing written.
  ok("fit block.nrrd -o q.json --n 2 --evals-per-n 100 --candidates 200 --voxel-size 0.5,0.5,1");
  EXPECT_EQ(slurp(dir_ / "p.json"), slurp(dir_ / "q.json"));
  Outcome bad = run("fit block.nrrd -o x.json --n 2 --voxel-size 0.5");
  EXPECT_EQ(bad.code, 2);
  EXPECT_NE(bad.err.find("block.nrrd: spacing: the file states voxel sides 0.5 0.5 1; --voxel-size 0.5 0.5 0.5 contradicts them"),
            std::string::npos)
      << bad.err;
  write_block_nrrd(dir_ / "cut.nrrd", 6, 4, 2, "spacings: 1 1 1\n", true);
  bad = run("fit cut.nrrd -o x.json --n 2");
  EXPECT_EQ(bad.code, 2);
  EXPECT_NE(bad.err.find("cut.nrrd: the data has 191 bytes where the sizes and type need 192"), std::string::npos) << bad.err;
  write_block_nrrd(dir_ / "bare.nrrd", 6, 4, 2, "");
  bad = run("fit bare.nrrd -o x.json --n 2");
  EXPECT_EQ(bad.code, 2);
  EXPECT_NE(bad.err.find("bare.nrrd: spacing: the file states no voxel size: give --voxel-size"), std::string::npos) << bad.err;
  EXPECT_FALSE(fs::exists(dir_ / "x.json"));
}

TEST_F(FitCli, CarriesTheShapesOwnMassIntoPropsAndTheExports) {
  // The cube [9, 11] × [−6, −4] × [2, 4]: V = 8, area 24, I = V a²/6 · 1 about its centre (a = 2),
  // exactly; two balls' union has other values. `export --mass shape` writes the cube's, scaled.
  write_cube(dir_ / "cube.off");
  ok("fit cube.off -o p.json --n 2 --evals-per-n 60 --candidates 200 --record r.json");
  const auto props = nlohmann::json::parse(ok("props p.json --json --scale 0.01 --density 2000").out);
  ASSERT_TRUE(props.contains("shape")) << props.dump();
  const auto& s = props["shape"];
  EXPECT_NEAR(s["volume"].get<double>(), 8e-6, 1e-18);
  EXPECT_NEAR(s["area"].get<double>(), 24e-4, 1e-15);
  EXPECT_NEAR(s["mass"].get<double>(), 0.016, 1e-15);
  EXPECT_NEAR(s["centroid"][0].get<double>(), 0.10, 1e-15) << "in the mesh's frame";
  EXPECT_NEAR(s["principal_moments"][2].get<double>(), 0.016 * 0.0004 / 6, 1e-18);
  EXPECT_GT(std::abs(props["union"]["volume"].get<double>() - 8e-6), 1e-7) << "the union differs from the shape";
  ok("export p.json --format liggghts --mass shape --scale 0.01 --density 2000 -o clump.txt");
  const std::string in = slurp(dir_ / "clump.txt.in");
  EXPECT_NE(in.find("with the fitted shape's own mass"), std::string::npos) << in;
  EXPECT_NE(in.find("mass 0.016"), std::string::npos) << in;
  EXPECT_NE(in.find("inertia_tensor 1.0666666666666"), std::string::npos) << in;  // 0.016 · 0.02² / 6
  // A particle without them, a format without mass, and a hand-edited value that is no solid's.
  Outcome bad = run("export " + std::string(QSPHERE_DATA_DIR) + "/particles/a.json --format liggghts --mass shape -o x.txt");
  EXPECT_EQ(bad.code, 2);
  EXPECT_NE(bad.err.find("meta.shape_mass: --mass shape needs the fitted shape's mass properties"), std::string::npos) << bad.err;
  bad = run("export p.json --format xyzr --mass shape -o x.txt");
  EXPECT_EQ(bad.code, 2);
  auto p = nlohmann::json::parse(slurp(dir_ / "p.json"));
  p["meta"]["shape_mass"]["inertia"][0][0] = 100.0;  // I1 > I2 + I3
  std::ofstream(dir_ / "edited.json") << p.dump();
  bad = run("props edited.json");
  EXPECT_EQ(bad.code, 2);
  EXPECT_NE(bad.err.find("edited.json: meta.shape_mass.inertia: is not a solid's"), std::string::npos) << bad.err;
  EXPECT_FALSE(fs::exists(dir_ / "x.txt"));
  // The impact with mass = "shape": m = ρ V (R_scene / R_particle)³, the cube's V = 8.
  ok("impact " + std::string(QSPHERE_DATA_DIR) + "/scenes/paper.toml --particle p.json --mass shape --impacts 20 -o imp");
  const auto summary = nlohmann::json::parse(slurp(dir_ / "imp" / "summary.json"));
  const double R = p["enveloping_radius"].get<double>(), k = 2.5e-3 / R;
  EXPECT_NEAR(summary["scene"]["mass_kg"].get<double>(), 2200 * 8 * k * k * k, 1e-12 * 2200 * 8 * k * k * k);
  EXPECT_EQ(summary["scene"]["mass_model"], "shape");
  bad = run("impact " + std::string(QSPHERE_DATA_DIR) + "/scenes/paper.toml --mass shape --impacts 20 -o imp2");
  EXPECT_EQ(bad.code, 2);
  EXPECT_NE(bad.err.find("reference.json: meta.shape_mass: mass = \"shape\""), std::string::npos) << bad.err;
  EXPECT_FALSE(fs::exists(dir_ / "imp2"));
}
