// Other tools' mesh files made solids: the mass properties of polyhedra against their closed forms
// (cube, tetrahedron, octahedron, moved and turned), one cube written in every format and
// variant giving the same solid, and each malformed mesh refused with its rule. The file's unit.
// Thread-safety: each test builds its own values.
#include <gtest/gtest.h>

#include <Eigen/Geometry>
#include <bit>
#include <cstring>
#include <string>

#include "geometry/base/error.hpp"
#include "geometry/shape/mesh_reader.hpp"
#include "geometry/shape/solid_mesh.hpp"

using namespace qsphere;

namespace {

// The unit cube [0, 1]³ as quads, counter-clockwise seen from outside.
const std::vector<Eigen::Vector3d> kCubeV{{0, 0, 0}, {1, 0, 0}, {1, 1, 0}, {0, 1, 0}, {0, 0, 1}, {1, 0, 1}, {1, 1, 1}, {0, 1, 1}};
const std::vector<std::vector<std::uint32_t>> kCubeF{{0, 3, 2, 1}, {4, 5, 6, 7}, {0, 1, 5, 4}, {2, 3, 7, 6}, {1, 2, 6, 5}, {0, 4, 7, 3}};

PolygonSoup soup(std::vector<Eigen::Vector3d> v, std::vector<std::vector<std::uint32_t>> f) {
  PolygonSoup s;
  s.vertices = std::move(v);
  s.faces = std::move(f);
  return s;
}

std::vector<std::array<std::uint32_t, 3>> triangulated(const std::vector<std::vector<std::uint32_t>>& f) {
  std::vector<std::array<std::uint32_t, 3>> t;
  for (const auto& p : f)
    for (std::size_t j = 1; j + 1 < p.size(); ++j) t.push_back({p[0], p[j], p[j + 1]});
  return t;
}

std::string off_text(const std::vector<Eigen::Vector3d>& v, const std::vector<std::vector<std::uint32_t>>& f) {
  std::string s = "OFF\n# a comment\n" + std::to_string(v.size()) + " " + std::to_string(f.size()) + " 0\n";
  for (const auto& x : v) s += std::to_string(x.x()) + " " + std::to_string(x.y()) + " " + std::to_string(x.z()) + "\n";
  for (const auto& p : f) {
    s += std::to_string(p.size());
    for (auto i : p) (s += ' ') += std::to_string(i);
    s += "\n";
  }
  return s;
}

std::string stl_ascii(const std::vector<Eigen::Vector3d>& v, const std::vector<std::array<std::uint32_t, 3>>& t) {
  std::string s = "solid cube\n";
  for (const auto& tri : t) {
    s += "  facet normal 0 0 0\n    outer loop\n";
    for (auto i : tri) s += "      vertex " + std::to_string(v[i].x()) + " " + std::to_string(v[i].y()) + " " + std::to_string(v[i].z()) + "\n";
    s += "    endloop\n  endfacet\n";
  }
  return s + "endsolid cube\n";
}

void put_le(std::string& s, std::uint32_t x) {
  for (int i = 0; i < 4; ++i) s += char((x >> (8 * i)) & 0xff);
}
void put_be(std::string& s, std::uint32_t x) {
  for (int i = 3; i >= 0; --i) s += char((x >> (8 * i)) & 0xff);
}

std::string stl_binary(const std::vector<Eigen::Vector3d>& v, const std::vector<std::array<std::uint32_t, 3>>& t) {
  std::string s = "solid but binary: the size decides";  // an 80-byte header that starts like ASCII
  s.resize(80, ' ');
  put_le(s, std::uint32_t(t.size()));
  for (const auto& tri : t) {
    for (int c = 0; c < 3; ++c) put_le(s, 0);  // normal
    for (auto i : tri)
      for (int c = 0; c < 3; ++c) put_le(s, std::bit_cast<std::uint32_t>(float(v[i][c])));
    s += std::string(2, '\0');
  }
  return s;
}

std::string ply_text(const std::vector<Eigen::Vector3d>& v, const std::vector<std::vector<std::uint32_t>>& f, const std::string& format) {
  std::string s = "ply\nformat " + format + " 1.0\ncomment made by a test\nelement vertex " + std::to_string(v.size()) +
                  "\nproperty float x\nproperty float y\nproperty float z\nproperty uchar red\nelement face " +
                  std::to_string(f.size()) + "\nproperty list uchar int vertex_indices\nend_header\n";
  const bool be = format == "binary_big_endian";
  auto put = [&](std::uint32_t x) { be ? put_be(s, x) : put_le(s, x); };
  for (const auto& x : v) {
    if (format == "ascii") {
      s += std::to_string(x.x()) + " " + std::to_string(x.y()) + " " + std::to_string(x.z()) + " 255\n";
    } else {
      for (int c = 0; c < 3; ++c) put(std::bit_cast<std::uint32_t>(float(x[c])));
      s += char(255);
    }
  }
  for (const auto& p : f) {
    if (format == "ascii") {
      s += std::to_string(p.size());
      for (auto i : p) (s += ' ') += std::to_string(i);
      s += "\n";
    } else {
      s += char(p.size());
      for (auto i : p) put(i);
    }
  }
  return s;
}

// The rule a malformed input is refused with ("" if accepted).
std::string refusal(const std::string& text, const std::string& ext) {
  try {
    make_solid_mesh(parse_polygon_soup(text, ext, "m" + ext), "m" + ext);
  } catch (const InputError& e) {
    return e.what();
  }
  return "";
}
std::string refusal(const PolygonSoup& s) {
  try {
    make_solid_mesh(s, "m.off");
  } catch (const InputError& e) {
    return e.what();
  }
  return "";
}
bool has(const std::string& m, const std::string& part) { return m.find(part) != std::string::npos; }

}  // namespace

// The mass properties are exact polynomial integrals: the cube's and the tetrahedron's values
// are reached to rounding (a few ε of the magnitude); 1e-14 leaves margin.
constexpr double kTol = 1e-14;

TEST(SolidMesh, ACubeMovedAndTurnedHasItsClosedFormMassProperties) {
  const SolidMesh cube = make_solid_mesh(soup(kCubeV, kCubeF), "cube");
  EXPECT_EQ(cube.triangles.size(), 12u);
  EXPECT_EQ(cube.components, 1u);
  const SolidMassProperties p = solid_mass_properties(cube);
  EXPECT_NEAR(p.volume, 1.0, kTol);
  EXPECT_LT(p.volume_error, 1e-14);
  EXPECT_TRUE(p.centroid.isApprox(Eigen::Vector3d(0.5, 0.5, 0.5), kTol));
  EXPECT_TRUE(p.inertia.isApprox(Eigen::Matrix3d::Identity() / 6, kTol)) << p.inertia;  // m a² / 6
  // Side 3, turned and moved far from the origin: V = 27, I = 27·9/6 in the turned frame.
  const Eigen::Matrix3d Q = Eigen::AngleAxisd(0.7, Eigen::Vector3d(1, 2, 3).normalized()).toRotationMatrix();
  const Eigen::Vector3d shift(1e3, -2e3, 5e2);
  std::vector<Eigen::Vector3d> v;
  for (const auto& x : kCubeV) v.push_back(Q * (3 * x) + shift);
  const SolidMassProperties q = solid_mass_properties(make_solid_mesh(soup(v, kCubeF), "cube3"));
  EXPECT_NEAR(q.volume, 27.0, 27 * 1e-12);  // coordinates ~2e3: rounding of ~ε·2e3 relative to side 3
  EXPECT_TRUE(q.centroid.isApprox(Q * Eigen::Vector3d(1.5, 1.5, 1.5) + shift, 1e-12));
  EXPECT_TRUE(q.inertia.isApprox(27.0 * 9 / 6 * Eigen::Matrix3d::Identity(), 1e-10)) << q.inertia;
}

TEST(SolidMesh, TheTetrahedronAndTheOctahedronHaveTheirClosedForms) {
  // Corner tetrahedron: V = 1/6, centroid (¼, ¼, ¼), about it I_xx = 1/80, I_xy = 1/480.
  const SolidMesh t = make_solid_mesh(soup({{0, 0, 0}, {1, 0, 0}, {0, 1, 0}, {0, 0, 1}}, {{0, 2, 1}, {0, 1, 3}, {0, 3, 2}, {1, 2, 3}}), "tet");
  const SolidMassProperties p = solid_mass_properties(t);
  EXPECT_NEAR(p.volume, 1.0 / 6, kTol);
  EXPECT_TRUE(p.centroid.isApprox(Eigen::Vector3d::Constant(0.25), kTol));
  EXPECT_NEAR(p.inertia(0, 0), 1.0 / 80, kTol);
  EXPECT_NEAR(p.inertia(0, 1), 1.0 / 480, kTol);
  // |x| + |y| + |z| ≤ 1: V = 4/3, ∫x² = 8 · 2!/5! = 2/15, so I = 4/15 on every axis.
  std::vector<Eigen::Vector3d> v{{1, 0, 0}, {-1, 0, 0}, {0, 1, 0}, {0, -1, 0}, {0, 0, 1}, {0, 0, -1}};
  std::vector<std::vector<std::uint32_t>> f;
  for (std::uint32_t x : {0u, 1u})
    for (std::uint32_t y : {2u, 3u})
      for (std::uint32_t z : {4u, 5u}) {
        const double s = (x == 0 ? 1 : -1) * (y == 2 ? 1 : -1) * (z == 4 ? 1 : -1);
        f.push_back(s > 0 ? std::vector<std::uint32_t>{x, y, z} : std::vector<std::uint32_t>{x, z, y});
      }
  const SolidMassProperties o = solid_mass_properties(make_solid_mesh(soup(v, f), "oct"));
  EXPECT_NEAR(o.volume, 4.0 / 3, kTol);
  EXPECT_TRUE(o.inertia.isApprox(4.0 / 15 * Eigen::Matrix3d::Identity(), kTol)) << o.inertia;
}

TEST(MeshReader, OneCubeInEveryFormatIsTheSameSolid) {
  const auto tri = triangulated(kCubeF);
  std::string obj = "# cube\nmtllib cube.mtl\no cube\n";
  for (const auto& x : kCubeV) obj += "v " + std::to_string(x.x()) + " " + std::to_string(x.y()) + " " + std::to_string(x.z()) + "\n";
  obj += "vt 0 0\nvn 0 0 1\ns off\nusemtl grey\n";
  for (const auto& p : kCubeF) {  // mixed index forms: positive with texture, negative with normal
    obj += "f";
    for (auto i : p) ((obj += ' ') += std::to_string(i % 2 ? int(i) + 1 : int(i) - 8)) += (i % 2 ? "/1" : "//1");
    obj += "\n";
  }
  const std::vector<std::pair<std::string, std::string>> files{
      {stl_ascii(kCubeV, tri), ".stl"},       {stl_binary(kCubeV, tri), ".STL"}, {obj, ".obj"},
      {off_text(kCubeV, kCubeF), ".off"},     {ply_text(kCubeV, kCubeF, "ascii"), ".ply"},
      {ply_text(kCubeV, kCubeF, "binary_little_endian"), ".ply"}, {ply_text(kCubeV, kCubeF, "binary_big_endian"), ".ply"}};
  for (const auto& [text, ext] : files) {
    const SolidMesh m = make_solid_mesh(parse_polygon_soup(text, ext, "cube" + ext), "cube" + ext);
    EXPECT_EQ(m.vertices.size(), 8u) << ext;
    EXPECT_EQ(m.triangles.size(), 12u) << ext;
    const SolidMassProperties p = solid_mass_properties(m);
    EXPECT_NEAR(p.volume, 1.0, kTol) << ext;
    EXPECT_TRUE(p.inertia.isApprox(Eigen::Matrix3d::Identity() / 6, kTol)) << ext;
    if (ext == ".stl" || ext == ".STL") {
      ASSERT_FALSE(m.repairs.empty());
      EXPECT_EQ(m.repairs[0], "merged 28 vertices at identical positions") << "36 corners listed, 8 points";
    }
  }
}

TEST(MeshReader, AnInwardFacingFileIsReversedAndSaysSo) {
  auto f = kCubeF;
  for (auto& p : f) std::reverse(p.begin(), p.end());
  const SolidMesh m = make_solid_mesh(soup(kCubeV, f), "inward");
  EXPECT_NEAR(solid_mass_properties(m).volume, 1.0, kTol);
  EXPECT_NE(std::find(m.repairs.begin(), m.repairs.end(), "reversed every face: the file's faces were oriented inwards"), m.repairs.end());
}

TEST(MeshReader, MalformedMeshesAreRefusedWithTheirRule) {
  auto f = kCubeF;
  // Open: one face missing.
  f.pop_back();
  EXPECT_TRUE(has(refusal(soup(kCubeV, f)), "open surface")) << refusal(soup(kCubeV, f));
  // Inconsistent orientation: one face reversed.
  f = kCubeF;
  std::reverse(f[2].begin(), f[2].end());
  EXPECT_TRUE(has(refusal(soup(kCubeV, f)), "inconsistent orientation")) << refusal(soup(kCubeV, f));
  // Non-manifold edge: a fin on the cube's edge 0–1 (three faces at the edge).
  f = kCubeF;
  auto v = kCubeV;
  v.push_back({0.5, -1, -1});
  f.push_back({0, 1, 8});
  f.push_back({1, 0, 8});
  EXPECT_TRUE(has(refusal(soup(v, f)), "non-manifold")) << refusal(soup(v, f));
  // Non-manifold vertex: two tetrahedra sharing only a vertex.
  std::vector<Eigen::Vector3d> tv{{0, 0, 0}, {1, 0, 0}, {0, 1, 0}, {0, 0, 1}, {-1, 0, 0}, {0, -1, 0}, {0, 0, -1}};
  std::vector<std::vector<std::uint32_t>> tf{{0, 2, 1}, {0, 1, 3}, {0, 3, 2}, {1, 2, 3}, {0, 4, 5}, {0, 6, 4}, {0, 5, 6}, {4, 6, 5}};
  EXPECT_TRUE(has(refusal(soup(tv, tf)), "non-manifold vertex: its faces form 2 separate fans")) << refusal(soup(tv, tf));
  // Degenerate faces: a repeated index; collinear vertices.
  f = kCubeF;
  f[0] = {0, 3, 3, 1};
  EXPECT_TRUE(has(refusal(soup(kCubeV, f)), "degenerate: a vertex repeats")) << refusal(soup(kCubeV, f));
  EXPECT_TRUE(has(refusal(soup({{0, 0, 0}, {1, 1, 1}, {2, 2, 2}}, {{0, 1, 2}})), "degenerate: zero area"));
  // Fewer than 3 vertices, an index out of range.
  EXPECT_TRUE(has(refusal(soup(kCubeV, {{0, 1}})), "at least 3 vertices"));
  EXPECT_TRUE(has(refusal(soup(kCubeV, {{0, 1, 9}})), "vertex index 9 out of range"));
  // Two cubes crossing each other: closed and oriented, but the faces cross.
  v = kCubeV;
  f = kCubeF;
  for (const auto& x : kCubeV) v.push_back(x + Eigen::Vector3d(0.5, 0.5, 0.5));
  for (auto p : kCubeF) {
    for (auto& i : p) i += 8;
    f.push_back(p);
  }
  EXPECT_TRUE(has(refusal(soup(v, f)), "self-intersecting")) << refusal(soup(v, f));
  // A cube inside a cube, both outward: nested shells.
  v = kCubeV;
  for (const auto& x : kCubeV) v.push_back(0.25 * x + Eigen::Vector3d::Constant(0.375));
  EXPECT_TRUE(has(refusal(soup(v, f)), "nested shell")) << refusal(soup(v, f));
  // The inner one reversed: a cavity (not supported), refused as such.
  for (std::size_t k = 6; k < 12; ++k) std::reverse(f[k].begin(), f[k].end());
  EXPECT_TRUE(has(refusal(soup(v, f)), "cavity")) << refusal(soup(v, f));
  // Tiny and huge meshes: a 1e-20 cube is a solid (its faces' areas are judged at their own
  // scale), sizes beyond what volumes can hold are refused as such, not as degenerate faces.
  auto scaled = [&](double k) {
    std::vector<Eigen::Vector3d> w;
    for (const auto& x : kCubeV) w.push_back(k * x);
    return soup(w, kCubeF);
  };
  EXPECT_NEAR(solid_mass_properties(make_solid_mesh(scaled(1e-20), "tiny")).volume, 1e-60, 1e-74);
  EXPECT_TRUE(has(refusal(scaled(1e-300)), "sizes from 1e-60 to 1e60 are supported")) << refusal(scaled(1e-300));
  EXPECT_TRUE(has(refusal(scaled(1e300)), "sizes from 1e-60 to 1e60 are supported")) << refusal(scaled(1e300));
  // Two separate cubes are one solid of two pieces.
  v = kCubeV;
  for (const auto& x : kCubeV) v.push_back(x + Eigen::Vector3d(3, 0, 0));
  for (std::size_t k = 6; k < 12; ++k) std::reverse(f[k].begin(), f[k].end());
  const SolidMesh two = make_solid_mesh(soup(v, f), "two");
  EXPECT_EQ(two.components, 2u);
  EXPECT_NEAR(solid_mass_properties(two).volume, 2.0, kTol);
}

TEST(MeshReader, MalformedFilesAreRefusedNamingTheLineOrElement) {
  std::string off = off_text(kCubeV, kCubeF);
  off.replace(off.find("1.000000 0.000000 0.000000"), 8, "nan     ");
  EXPECT_EQ(refusal(off, ".off"), "m.off: line 5: a vertex coordinate must be finite");
  EXPECT_TRUE(has(refusal("OFF\n100000000 1 0\n0 0 0\n", ".off"), "line 2: the vertex count 100000000 is more than the"))
      << "a forged count is refused before allocating";
  EXPECT_TRUE(has(refusal(off_text(kCubeV, kCubeF) + "1 2 3\n", ".off"), "more data than the header's counts"));
  EXPECT_EQ(refusal("v 0 0 0\nv 1 0 0\nl 1 2\n", ".obj"),
            "m.obj: line 3: 'l' (points, lines, free-form geometry) is not a triangle or polygon face");
  EXPECT_EQ(refusal("v 0 0 0\nf 1 2 3\n", ".obj"), "m.obj: line 2: vertex index 2 out of range (1 vertices so far)");
  EXPECT_EQ(refusal("vertex 0 0 0\n", ".obj"), "m.obj: line 1: unknown statement 'vertex'");
  EXPECT_TRUE(has(refusal("solid x\n facet normal 0 0 1\n outer loop\n vertex 0 0 0\n vertex 1 0 0\n endloop\n", ".stl"),
                  "line 6: expected 'vertex'"));
  EXPECT_TRUE(has(refusal("solid x\n", ".stl"), "the file ends before 'endsolid'"));
  std::string bin = stl_binary(kCubeV, triangulated(kCubeF));
  bin[0] = 'x';  // not "solid", and one byte short
  bin.pop_back();
  EXPECT_TRUE(has(refusal(bin, ".stl"), "neither ASCII STL")) << refusal(bin, ".stl");
  EXPECT_TRUE(has(refusal("ply\nformat binary_middle_endian 1.0\nend_header\n", ".ply"), "unknown format"));
  std::string ply = ply_text(kCubeV, kCubeF, "binary_little_endian");
  ply.resize(ply.size() - 3);
  EXPECT_TRUE(has(refusal(ply, ".ply"), "face 5: a list count beyond the file's end")) << refusal(ply, ".ply");
  EXPECT_TRUE(has(refusal("", ".3ds"), "not a mesh file"));
  // A weight that overflows the coordinates; an ASCII facet named by its own line; a PLY comment
  // mentioning end_header; many empty elements bounded by the data, not read row by row.
  EXPECT_EQ(refusal("v 1e300 0 0 1e-300\n", ".obj"), "m.obj: line 1: the vertex divided by its weight w is not finite");
  EXPECT_TRUE(has(refusal("solid x\nfacet normal 0 0 1\n outer loop\n vertex 0 0 0\n vertex 1 0 0\n vertex 0 1 0\n endloop\nendfacet\nendsolid x\n", ".stl"),
                  "facet 0 (line 2): open surface"));
  const std::string commented = ply_text(kCubeV, kCubeF, "ascii").insert(4, "comment not yet end_header here\n");
  EXPECT_EQ(refusal(commented, ".ply"), "");
  std::string empties = "ply\nformat binary_little_endian 1.0\n";
  for (int i = 0; i < 1000; ++i) empties += "element e" + std::to_string(i) + " 1\n";
  empties += "element vertex 10\nproperty float x\nproperty float y\nproperty float z\nend_header\n";
  empties += std::string(64, '\0');
  EXPECT_TRUE(has(refusal(empties, ".ply"), "element vertex: 10 rows are more than the data can hold")) << refusal(empties, ".ply");
}

TEST(MeshReader, ObjVertexColoursAreIgnored) {
  std::string obj;
  for (const auto& x : kCubeV) obj += "v " + std::to_string(x.x()) + " " + std::to_string(x.y()) + " " + std::to_string(x.z()) + " 0.5 0.2 0.9\n";
  for (const auto& p : kCubeF) {
    obj += "f";
    for (auto i : p) (obj += ' ') += std::to_string(i + 1);
    obj += "\n";
  }
  const SolidMesh m = make_solid_mesh(parse_polygon_soup(obj, ".obj", "c.obj"), "c.obj");
  EXPECT_NEAR(solid_mass_properties(m).volume, 1.0, kTol) << "r g b after x y z are colours, not a weight";
}
