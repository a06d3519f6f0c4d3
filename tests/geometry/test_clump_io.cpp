// Readers of other tools' clump files (clump_io): each format read back to the balls written,
// O moved to the bounding box's centre, and each kind of malformed file refused naming its line.
#include <gtest/gtest.h>

#include <fstream>
#include <string>

#include "geometry/model/clump_io.hpp"
#include "geometry/base/error.hpp"

using namespace qsphere;

namespace {

// The balls of a record in the file's frame (the shift undone).
std::vector<std::array<double, 4>> file_balls(const ClumpRecord& r) {
  std::vector<std::array<double, 4>> b;
  for (const Sphere& s : r.file.particle.spheres) {
    const Eigen::Vector3d c = s.centre + r.file_origin;
    b.push_back({c.x(), c.y(), c.z(), s.radius});
  }
  return b;
}

// The message of the InputError parsing `text` raises ("" when none).
std::string error_of(const std::string& text, InputFormat f) {
  try {
    parse_clumps(text, "clumps.txt", f);
  } catch (const InputError& e) {
    return e.what();
  }
  return "";
}

const std::vector<std::array<double, 4>> kTwo = {{1, 2, 3, 0.5}, {1.5, 2, 3, 0.25}};

}  // namespace

TEST(ClumpIo, XyzrAndLiggghtsFilesGiveTheirBallsAboutTheBoxCentre) {
  for (InputFormat f : {InputFormat::Xyzr, InputFormat::Liggghts}) {
    const auto r = parse_clumps("# two balls\n1 2 3 0.5\n\n1.5 2 3 0.25  # the small one\n", "a.txt", f);
    ASSERT_EQ(r.size(), 1u);
    EXPECT_EQ(file_balls(r[0]), kTwo);
    // The box spans x ∈ [0.5, 1.75], y ∈ [1.5, 2.5], z ∈ [2.5, 3.5].
    EXPECT_EQ(r[0].file_origin, Eigen::Vector3d(1.125, 2, 3));
    // Both balls reach 0.625 from there: 0.125 + 0.5 and 0.375 + 0.25.
    EXPECT_DOUBLE_EQ(r[0].file.particle.enveloping_radius, 0.625);
    EXPECT_EQ(r[0].file.meta["input_format"], to_string(f));
  }
}

TEST(ClumpIo, CsvWithOrWithoutAHeaderAndWithClumpIds) {
  EXPECT_EQ(file_balls(parse_clumps("1,2,3,0.5\n1.5,2,3,0.25\n", "a.csv", InputFormat::Csv)[0]), kTwo);
  EXPECT_EQ(file_balls(parse_clumps("Diameter,z,y,x\n1,3,2,1\n0.5,3,2,1.5\n", "a.csv", InputFormat::Csv)[0]), kTwo);
  const auto r = parse_clumps("x,y,z,radius,clump\n1,2,3,0.5,a\n0,0,0,1,b\n1.5,2,3,0.25,a\n", "a.csv", InputFormat::Csv);
  ASSERT_EQ(r.size(), 2u);
  EXPECT_EQ(r[0].id, "a");
  EXPECT_EQ(file_balls(r[0]), kTwo);
  EXPECT_EQ(r[1].id, "b");
}

TEST(ClumpIo, YadeTextClumpsGivesOneClumpPerId) {
  const std::string text =
      "#format x_y_z_r_clumpId\n# exported\n1 2 3 0.5 7\n1.5 2 3 0.25 7\n0 0 0 1 9\n0.5 0 0 1 9\n";
  const auto r = parse_clumps(text, "c.txt", InputFormat::YadeClumps);
  ASSERT_EQ(r.size(), 2u);
  EXPECT_EQ(r[0].id, "7");
  EXPECT_EQ(file_balls(r[0]), kTwo);
  EXPECT_EQ(r[1].id, "9");
  EXPECT_EQ(r[1].file.particle.spheres.size(), 2u);
  EXPECT_EQ(r[1].file.meta["clump"], "9");
}

TEST(ClumpIo, LammpsMoleculeFileGivesCoordsAndDiameters) {
  const std::string text =
      "two-ball clump for fix rigid/small\n\n2 atoms\n1.2 mass\n1.1 2 3 com\n\nCoords\n\n1 1 2 3\n2 1.5 2 3\n\n"
      "Types\n\n1 1\n2 1\n\nDiameters\n\n2 0.5   # the small one\n1 1.0\n";
  const auto r = parse_clumps(text, "c.mol", InputFormat::LammpsMolecule);
  ASSERT_EQ(r.size(), 1u);
  EXPECT_EQ(file_balls(r[0]), kTwo);
}

TEST(ClumpIo, LinesOfOnlyVerticalTabsOrFormFeedsAreBlank) {
  // Found by fuzz_clumps: a header line of "\v" had no fields, and its last one was read.
  const auto r = parse_clumps("t\n\v\n1 atoms\n\f\nCoords\n\n1 0 0 0\n\nDiameters\n\v\n1 2\n", "c.mol", InputFormat::LammpsMolecule);
  ASSERT_EQ(r.size(), 1u);
  EXPECT_EQ(r[0].file.particle.spheres[0].radius, 1.0);
  EXPECT_EQ(parse_clumps("\v\n0 0 0 1\n", "a.xyzr", InputFormat::Xyzr).size(), 1u);
}

TEST(ClumpIo, FormatFollowsTheExtensionUnlessGiven) {
  EXPECT_EQ(input_format_of("a.json", {}), InputFormat::Particle);
  EXPECT_EQ(input_format_of("a.XYZR", {}), InputFormat::Xyzr);
  EXPECT_EQ(input_format_of("a.csv", {}), InputFormat::Csv);
  EXPECT_EQ(input_format_of("a.mol", {}), InputFormat::LammpsMolecule);
  EXPECT_EQ(input_format_of("a.txt", InputFormat::YadeClumps), InputFormat::YadeClumps);
  EXPECT_THROW(input_format_of("a.dat", {}), InputError);
  EXPECT_THROW(parse_input_format("vtk"), InputError);
  EXPECT_EQ(parse_input_format("lammps"), InputFormat::LammpsMolecule);
}

TEST(ClumpIo, MalformedFilesNameTheLineAndTheRule) {
  struct Case {
    InputFormat f;
    std::string text, want;
  };
  const std::vector<Case> cases = {
      {InputFormat::Xyzr, "1 2 3 0.5\n1 2 3\n", "clumps.txt: line 2: expected 4 numbers"},
      {InputFormat::Xyzr, "1 2 3 0.5\n1 2 x 0.5\n", "line 2: z 'x' is not a number"},
      {InputFormat::Xyzr, "1 2 3 0.5 9\n", "line 1: expected 4 numbers"},
      {InputFormat::Xyzr, "1 2 3 -0.5\n", "line 1: radius must be > 0"},
      {InputFormat::Xyzr, "1 2 3 inf\n", "line 1: r 'inf' is not finite"},
      {InputFormat::Xyzr, "1 2 3 nan\n", "line 1: r 'nan' is not finite"},
      {InputFormat::Xyzr, "# nothing\n", "no spheres"},
      {InputFormat::Liggghts, "0 0 0 1\n0 0 0 0\n", "line 2: radius must be > 0"},
      {InputFormat::Csv, "x,y,z,r,colour\n0,0,0,1,red\n", "line 1: unknown column 'colour'"},
      {InputFormat::Csv, "x,y,z\n0,0,0\n", "line 1: the header must name x, y, z and r"},
      {InputFormat::Csv, "x,y,z,r\n0,0,0,1\n0,0,1\n", "line 3: expected 4 comma-separated fields, found 3"},
      {InputFormat::Csv, "x,x,z,r\n", "line 1: column 'x' given twice"},
      {InputFormat::YadeClumps, "0 0 0 1 1\n0 0 0 1\n", "line 2: expected 5 fields x y z r clumpId"},
      {InputFormat::YadeClumps, "0 0 0 1 1\n1 0 0 1 2\n2 0 0 1 1\n", "line 3: clump 1 reappears"},
      {InputFormat::YadeClumps, "0 0 0 1 1.5\n", "line 1: clumpId '1.5' is not an integer"},
      {InputFormat::LammpsMolecule, "t\n2 atoms\n\nCoords\n\n1 0 0 0\n2 1 0 0\n", "Diameters: missing section"},
      {InputFormat::LammpsMolecule, "t\n2 atoms\n2 widgets\n", "line 3: unknown header line '2 widgets'"},
      {InputFormat::LammpsMolecule, "t\n2 atoms\n\nCoords\n\n1 0 0 0\n1 1 0 0\n", "line 7: atom id 1 given twice"},
      {InputFormat::LammpsMolecule, "t\n2 atoms\n\nCoords\n\n1 0 0 0\n3 1 0 0\n", "line 7: atom id 3 outside 1..2"},
      {InputFormat::LammpsMolecule, "t\n2 atoms\n\nCoords\n\n1 0 0 0\n", "line 4: Coords has 1 rows, the header says 2"},
      {InputFormat::LammpsMolecule, "t\n1 atoms\n\nCharges\n\n1 0\n\nVelocities\n", "line 8: unknown section 'Velocities'"},
      {InputFormat::LammpsMolecule, "t\n1 atoms\n\nDiameters\n\n1 -1\n\nCoords\n\n1 0 0 0\n", "line 6: diameter must be > 0"},
      {InputFormat::LammpsMolecule, "t\n\nCoords\n", "header: needs 'N atoms'"},
      {InputFormat::LammpsMolecule, "t\n100000000000 atoms\n\nCoords\n\n1 0 0 0\n", "header: 100000000000 atoms, but the file has only 6 lines"},
  };
  for (const Case& c : cases) {
    SCOPED_TRACE(c.text);
    const std::string e = error_of(c.text, c.f);
    EXPECT_NE(e.find(c.want), std::string::npos) << e;
  }
}

TEST(ClumpIo, SeveralClumpsNeedAnId) {
  const std::string path = testing::TempDir() + "/clumps_ids.txt";
  {
    std::ofstream o(path);
    o << "0 0 0 1 4\n0.5 0 0 1 4\n3 0 0 1 5\n";
  }
  EXPECT_THROW(read_clump(path, InputFormat::YadeClumps), InputError);
  EXPECT_EQ(read_clump(path, InputFormat::YadeClumps, "5").file.particle.spheres.size(), 1u);
  EXPECT_THROW(read_clump(path, InputFormat::YadeClumps, "6"), InputError);
}
