// Clump export: every format is read back and checked against the particle, scale and mass.
#include <gtest/gtest.h>

#include <Eigen/Geometry>
#include <sstream>
#include <string>

#include "geometry/base/error.hpp"
#include "geometry/export/clump_export.hpp"
#include "geometry/model/regular_particle.hpp"

using namespace qsphere;

namespace {
constexpr double kScale = 0.0025, kDensity = 2200.0;

struct Fixture {
  Particle p = generate_regular_particle({60, 0.35, 0.05, GridKind::Fibonacci, 3}).particle;
  MassProperties m = mass_properties(p);
  std::vector<ExportFile> run(ClumpFormat f) const { return export_clump(p, m, {f, kScale, kDensity}); }
};

// Data lines of whitespace-separated numbers, skipping '#' comments.
std::vector<std::vector<double>> rows(const std::string& text, char sep = ' ') {
  std::vector<std::vector<double>> out;
  std::istringstream in(text);
  std::string line;
  while (std::getline(in, line)) {
    if (line.empty() || line[0] == '#') continue;
    for (char& c : line)
      if (c == sep) c = ' ';
    std::istringstream ls(line);
    std::vector<double> v;
    double x;
    while (ls >> x) v.push_back(x);
    if (!v.empty()) out.push_back(v);
  }
  return out;
}

// The scaled values are printed with 17 digits and parse back bit for bit.
void expect_spheres(const Particle& p, const std::vector<std::vector<double>>& r, std::size_t cols) {
  ASSERT_EQ(r.size(), p.spheres.size());
  for (std::size_t i = 0; i < r.size(); ++i) {
    ASSERT_EQ(r[i].size(), cols);
    EXPECT_EQ(r[i][0], p.spheres[i].centre.x() * kScale);
    EXPECT_EQ(r[i][1], p.spheres[i].centre.y() * kScale);
    EXPECT_EQ(r[i][2], p.spheres[i].centre.z() * kScale);
    EXPECT_EQ(r[i][3], p.spheres[i].radius * kScale);
  }
}
}  // namespace

TEST(ClumpExport, PlainLiggghtsAndYadeReadBack) {
  const Fixture f;
  expect_spheres(f.p, rows(f.run(ClumpFormat::Xyzr)[0].content), 4);
  const std::string lig = f.run(ClumpFormat::Liggghts)[0].content;
  EXPECT_EQ(lig.find('#'), std::string::npos) << "LIGGGHTS sphere files carry no comments";
  expect_spheres(f.p, rows(lig), 4);
  const auto yade = rows(f.run(ClumpFormat::Yade)[0].content);
  expect_spheres(f.p, yade, 5);
  for (const auto& r : yade) EXPECT_EQ(r[4], 0.0) << "one clump, id 0";
}

namespace {
// The exported clump, read back into particle units, must have its centroid at the origin and a
// diagonal inertia tensor (the principal frame), recomputed independently by the exact
// integrator: 1e-12 relative covers the rounding of the rotation and scaling.
void expect_principal_frame(const std::vector<Eigen::Vector4d>& spheres, const Fixture& f, const Eigen::Vector3d& moi,
                            double mass) {
  Particle q;
  for (const auto& s : spheres) q.spheres.push_back({s.head<3>() / kScale, s[3] / kScale});
  const MassProperties m = mass_properties(q);
  EXPECT_NEAR(m.centroid.norm(), 0.0, 1e-12);
  const double I = m.inertia.diagonal().maxCoeff();
  EXPECT_NEAR(m.inertia(0, 1), 0.0, 1e-12 * I);
  EXPECT_NEAR(m.inertia(0, 2), 0.0, 1e-12 * I);
  EXPECT_NEAR(m.inertia(1, 2), 0.0, 1e-12 * I);
  const double L5 = std::pow(kScale, 5) * kDensity;
  for (int i = 0; i < 3; ++i) EXPECT_NEAR(moi[i], m.inertia(i, i) * L5, 1e-10 * moi[i]);
  EXPECT_NEAR(mass, m.volume * std::pow(kScale, 3) * kDensity, 1e-12 * mass);
  EXPECT_NEAR(m.volume, f.m.volume, 1e-12 * f.m.volume);
}
}  // namespace

TEST(ClumpExport, LammpsMoleculeIsInThePrincipalFrameWithExactMass) {
  const Fixture f;
  const std::string t = f.run(ClumpFormat::LammpsMolecule)[0].content;
  auto header = [&](const std::string& key) {
    std::istringstream in(t);
    std::string line;
    while (std::getline(in, line))
      if (line.size() > key.size() && line.compare(line.size() - key.size(), key.size(), key) == 0) {
        std::istringstream ls(line);
        std::vector<double> v;
        double x;
        while (ls >> x) v.push_back(x);
        return v;
      }
    return std::vector<double>{};
  };
  ASSERT_EQ(header(" atoms").size(), 1u);
  EXPECT_EQ(header(" atoms")[0], double(f.p.spheres.size()));
  const auto com = header(" com"), inertia = header(" inertia");
  ASSERT_EQ(com.size(), 3u);
  ASSERT_EQ(inertia.size(), 6u);
  EXPECT_EQ(com, std::vector<double>({0, 0, 0}));
  EXPECT_EQ(inertia[3], 0.0);
  auto section = [&](const std::string& name) {
    const std::size_t at = t.find("\n" + name + "\n");
    EXPECT_NE(at, std::string::npos) << name;
    const std::size_t start = at + name.size() + 2;
    const std::size_t end = t.find("\n\n", start + 1);
    return rows(t.substr(start, end == std::string::npos ? std::string::npos : end - start));
  };
  const auto coords = section("Coords"), diam = section("Diameters"), masses = section("Masses"), types = section("Types");
  ASSERT_EQ(coords.size(), f.p.spheres.size());
  ASSERT_EQ(diam.size(), f.p.spheres.size());
  ASSERT_EQ(masses.size(), f.p.spheres.size());
  ASSERT_EQ(types.size(), f.p.spheres.size());
  std::vector<Eigen::Vector4d> sp;
  for (std::size_t i = 0; i < coords.size(); ++i) {
    EXPECT_EQ(coords[i][0], double(i + 1));
    EXPECT_EQ(diam[i][1], 2 * f.p.spheres[i].radius * kScale);
    sp.emplace_back(coords[i][1], coords[i][2], coords[i][3], 0.5 * diam[i][1]);
  }
  expect_principal_frame(sp, f, Eigen::Vector3d(inertia[0], inertia[1], inertia[2]), header(" mass")[0]);
}

TEST(ClumpExport, DemEngineCsvIsInThePrincipalFrameWithMassFile) {
  const Fixture f;
  const auto files = f.run(ClumpFormat::DemeCsv);
  ASSERT_EQ(files.size(), 3u);  // the CSV, the mass file, the LoadClumpType call
  EXPECT_EQ(files[2].suffix, ".cpp");
  EXPECT_NE(files[2].content.find("DEMSim.LoadClumpType("), std::string::npos);
  EXPECT_EQ(files[0].content.substr(0, 8), "x,y,z,r\n");
  const auto r = rows(files[0].content.substr(8), ',');
  ASSERT_EQ(r.size(), f.p.spheres.size());
  std::vector<Eigen::Vector4d> sp;
  for (const auto& row : r) sp.emplace_back(row[0], row[1], row[2], row[3]);
  EXPECT_EQ(files[1].suffix, ".props.txt");
  std::istringstream props(files[1].content);
  std::string line, key;
  double mass = 0;
  Eigen::Vector3d moi = Eigen::Vector3d::Zero();
  while (std::getline(props, line)) {
    std::istringstream ls(line);
    ls >> key;
    if (key == "mass") ls >> mass;
    if (key == "moi") ls >> moi.x() >> moi.y() >> moi.z();
  }
  expect_principal_frame(sp, f, moi, mass);
}

TEST(ClumpExport, VtpHasCentresAndRadii) {
  const Fixture f;
  const std::string t = f.run(ClumpFormat::Vtp)[0].content;
  EXPECT_NE(t.find("NumberOfPoints=\"" + std::to_string(f.p.spheres.size()) + "\""), std::string::npos);
  const std::size_t rs = t.find("Name=\"radius\"");
  ASSERT_NE(rs, std::string::npos);
  const std::size_t b = t.find('>', rs) + 1, e = t.find("</DataArray>", b);
  const auto radii = rows(t.substr(b, e - b));
  ASSERT_EQ(radii.size(), f.p.spheres.size());
  for (std::size_t i = 0; i < radii.size(); ++i) EXPECT_EQ(radii[i][0], f.p.spheres[i].radius * kScale);
}

TEST(ClumpExport, UnknownFormatAndBadScaleAreRejected) {
  EXPECT_THROW(parse_clump_format("pfc"), qsphere::InputError);
  const Fixture f;
  EXPECT_THROW(export_clump(f.p, f.m, {ClumpFormat::Xyzr, 0.0, 1.0}), qsphere::InputError);
}
