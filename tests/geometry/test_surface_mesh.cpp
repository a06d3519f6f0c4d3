// Crease-conforming meshes: CGAL's checks, vertices and crease vertices on the true surface,
// chord error within tolerance, volume convergence order, curved quadrature accuracy, file output.
#include <gtest/gtest.h>
#include <zlib.h>

#include <cstring>

#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>
#include <numbers>
#include <random>
#include <sstream>

#include "geometry/base/error.hpp"
#include "geometry/statistics/exact_statistics.hpp"
#include "geometry/mesh/mesh_integrals.hpp"
#include "geometry/model/regular_particle.hpp"
#include "geometry/mesh/surface_mesh.hpp"
#include "geometry/mesh/mesh_check.hpp"
#include "geometry/mesh/mesh_file.hpp"
#include "test_support.hpp"

using namespace qsphere;
using test::make_particle;

namespace {
// CGAL's topology checks of either mesh kind all pass.
void expect_closed_manifold_outward(const MeshReport& r) {
  EXPECT_TRUE(r.closed);
  EXPECT_TRUE(r.manifold);
  EXPECT_TRUE(r.outward);
  EXPECT_FALSE(r.self_intersecting);
}

void expect_sound(const TriangleMesh& m, const Particle& p, double tol) {
  const MeshReport r = check_mesh(m, p);
  expect_closed_manifold_outward(r);
  // Vertices are placed on their subsphere in double and the caster's ρ is exact: the issue's
  // bar is 1e-12 R; rounding gives a few 1e-16.
  EXPECT_LE(r.max_vertex_error, 1e-12);
  EXPECT_LE(r.max_crease_error, 1e-12);
  EXPECT_LE(r.max_chord_error, tol);
}
}  // namespace

TEST(SurfaceMesh, OneTwoAndFourBallsAreSound) {
  const double s = 1 / std::sqrt(3.0);
  Particle tet;
  for (const Eigen::Vector3d& v : {Eigen::Vector3d(s, s, s), Eigen::Vector3d(s, -s, -s), Eigen::Vector3d(-s, s, -s), Eigen::Vector3d(-s, -s, s)})
    tet.spheres.push_back({0.4 * v, 0.6});
  for (const Particle& p : {make_particle({{0, 0, 0.3, 0.7}}), make_particle({{0.2, 0, 0, 0.8}, {-0.2, 0, 0, 0.8}}), tet}) {
    const TriangleMesh m = mesh_outer_surface(p, {2e-3});
    expect_sound(m, p, 2e-3);
  }
  const MeshReport r = check_mesh(mesh_outer_surface(tet, {2e-3}), tet);
  EXPECT_EQ(r.corners, 4u) << "corners are mesh vertices";
}

TEST(SurfaceMesh, ReferenceParticleIsClosedManifoldAndOnTheSurface) {
  const Particle p = generate_regular_particle({}).particle;
  const TriangleMesh m = mesh_outer_surface(p, {1e-3});
  expect_sound(m, p, 1e-3);
  const MeshReport r = check_mesh(m, p);
  EXPECT_GT(r.crease_vertices, 1000u);
  // Every triangle lies on one subsphere: no triangle straddles a crease.
  for (std::size_t t = 0; t < m.triangles.size(); ++t)
    for (int c : m.triangles[t]) {
      const auto& sp = m.spheres[c];
      EXPECT_TRUE(sp[0] == m.triangle_sphere[t] || sp[1] == m.triangle_sphere[t] || sp[2] == m.triangle_sphere[t]);
    }
}

TEST(SurfaceMesh, VolumeConvergesAtSecondOrderInEdgeLength) {
  // Flat triangles cut a sagitta ~h²/r from each patch: volume error ∝ h² ∝ tolerance. A 10×
  // smaller tolerance must cut the error by 10^(1 ± 0.2).
  const Particle p = generate_regular_particle({}).particle;
  const double V = mass_properties(p).volume;
  const double e1 = V - check_mesh(mesh_outer_surface(p, {1e-2}), p).volume;
  const double e2 = V - check_mesh(mesh_outer_surface(p, {1e-3}), p).volume;
  EXPECT_GT(e1, 0);
  EXPECT_GT(e2, 0) << "an inscribed mesh has less volume";
  const double order_in_tolerance = std::log10(e1 / e2);
  EXPECT_NEAR(order_in_tolerance, 1.0, 0.2) << e1 << " " << e2;
}

TEST(SurfaceMesh, CurvedQuadratureConvergesFastToTheExactMean) {
  const Particle p = generate_regular_particle({}).particle;
  ExactOptions o;
  o.tol = 1e-13;
  const ExactProfile e = exact_profile(p, o);
  const MeshIntegrals c2 = integrate_mesh(mesh_outer_surface(p, {1e-2}), p, MeshQuadrature::CurvedDegree5);
  const MeshIntegrals c3 = integrate_mesh(mesh_outer_surface(p, {1e-3}), p, MeshQuadrature::CurvedDegree5);
  const MeshIntegrals f3 = integrate_mesh(mesh_outer_surface(p, {1e-3}), p, MeshQuadrature::FlatCentroid);
  const double err2 = std::abs(c2.z_mean_solid_angle - e.solid_angle.z_mean);
  const double err3 = std::abs(c3.z_mean_solid_angle - e.solid_angle.z_mean);
  // Degree-5 rule on exact curved triangles: O(h^6) = O(tol^3); measured 7e-8 → 5e-12.
  EXPECT_LT(err3, 1e-10);
  EXPECT_GT(err2 / err3, 100.0);
  EXPECT_NEAR(c3.solid_angle, 4 * std::numbers::pi, 1e-7);
  EXPECT_NEAR(c3.area, e.surface.total, 1e-7);
  EXPECT_GT(std::abs(f3.z_mean_solid_angle - e.solid_angle.z_mean), 100 * err3) << "flat is far worse";
}

TEST(SurfaceMesh, OverhangsAndHolesCannotBeMeshed) {
  EXPECT_THROW(mesh_outer_surface(make_particle({{0, 0, 0.7, 0.3}})), qsphere::GeometryError);
  Particle p = test::random_particle(2, 30, 0.2, 0.5);
  p.spheres.push_back({Eigen::Vector3d::Zero(), 0.3});
  EXPECT_THROW(mesh_outer_surface(p), qsphere::GeometryError);
}

TEST(SurfaceMesh, TextFormatsCarrySeventeenDigits) {
  const Particle p = make_particle({{0.2, 0, 0, 0.8}, {-0.2, 0, 0, 0.8}});
  const TriangleMesh m = mesh_outer_surface(p, {1e-2});
  // OFF: header, counts, then vertices that parse back to the exact doubles.
  std::istringstream off(mesh_to_string(m, "off"));
  std::string tag;
  std::size_t nv, nf, ne;
  off >> tag >> nv >> nf >> ne;
  EXPECT_EQ(tag, "OFF");
  ASSERT_EQ(nv, m.vertices.size());
  EXPECT_EQ(nf, m.triangles.size());
  for (std::size_t i = 0; i < nv; ++i) {
    double x, y, z;
    off >> x >> y >> z;
    ASSERT_EQ(x, m.vertices[i].x());
    ASSERT_EQ(y, m.vertices[i].y());
    ASSERT_EQ(z, m.vertices[i].z());
  }
  for (const char* ext : {"obj", "ply", "stl", "vtp"}) EXPECT_GT(mesh_to_string(m, ext).size(), 1000u) << ext;
  const std::string vtp = mesh_to_string(m, "vtp");
  EXPECT_NE(vtp.find("NumberOfPolys=\"" + std::to_string(m.triangles.size()) + "\""), std::string::npos);
  EXPECT_THROW(mesh_to_string(m, "xyz"), qsphere::InputError);
}

namespace {
// A union mesh is sound: closed, 2-manifold, no self-intersection, its shells those the exact
// union finds and facing out of the solid; vertices on the surface to the 1e-12 R
// (rounding leaves a few 1e-16); its flat volume within the chord error of the exact union's
// (each triangle cuts off at most its area times the chord error: V − A·tol ≤ V_mesh ≤ V).
void expect_sound_union(const TriangleMesh& m, const Particle& p, double tol) {
  const MeshReport r = check_union_mesh(m, p);
  expect_closed_manifold_outward(r);
  const double R = p.enveloping_radius;
  EXPECT_LE(r.max_vertex_error, 1e-12 * R);
  EXPECT_LE(r.max_crease_error, 1e-12 * R);
  EXPECT_LE(r.max_chord_error, tol * R);
  const MassProperties u = union_mass_properties(p);
  EXPECT_LE(r.volume, u.volume * (1 + 1e-12));
  EXPECT_GE(r.volume, u.volume - u.area * tol * R);
}
}  // namespace

TEST(UnionMesh, ReferenceParticleHasAnOuterShellAndTheCoreAsACavity) {
  const Particle p = generate_regular_particle({}).particle;
  const TriangleMesh m = mesh_union(p, {1e-3});
  expect_sound_union(m, p, 1e-3);
  ASSERT_EQ(m.shell_cavity.size(), 2u);
  EXPECT_NE(m.shell_cavity[0], m.shell_cavity[1]);
}

TEST(UnionMesh, ClumpsThatAreNoRadialGraphAreMeshedWhole) {
  // O outside the chain; a tetrahedral cluster; a random clump in several pieces; two hollow
  // clumps side by side (two pieces, two cavities), far from O.
  Particle chain, tet, random, hollow2;
  for (int i = 0; i < 5; ++i) chain.spheres.push_back({{1.0 + 0.5 * i, 0.3, -0.2}, 0.35 + 0.02 * i});
  const double s = 1 / std::sqrt(3.0);
  for (const Eigen::Vector3d& v : {Eigen::Vector3d(s, s, s), Eigen::Vector3d(s, -s, -s), Eigen::Vector3d(-s, s, -s), Eigen::Vector3d(-s, -s, s)})
    tet.spheres.push_back({Eigen::Vector3d(3, 0, 0) + 0.5 * v, 0.45});
  std::mt19937_64 rng(11);
  std::uniform_real_distribution<double> U(-1, 1), Rr(0.1, 0.35);
  for (int i = 0; i < 60; ++i) random.spheres.push_back({{1.5 * U(rng), 1.5 * U(rng), 1.5 * U(rng)}, Rr(rng)});
  const Particle ref = generate_regular_particle({}).particle;
  for (const Eigen::Vector3d& c : {Eigen::Vector3d(-1.2, 5, 0), Eigen::Vector3d(1.3, 5, 0.2)})
    for (const Sphere& b : ref.spheres) hollow2.spheres.push_back({c + b.centre, b.radius});
  for (Particle* p : {&chain, &tet, &random, &hollow2}) {
    *p = test::with_envelope(*p);
    SCOPED_TRACE(p->spheres.size());
    expect_sound_union(mesh_union(*p, {2e-3}), *p, 2e-3);
  }
  const TriangleMesh h = mesh_union(hollow2, {2e-3});
  EXPECT_EQ(std::count(h.shell_cavity.begin(), h.shell_cavity.end(), true), 2);
  EXPECT_EQ(h.shell_cavity.size(), 4u);
}

// One compressed VTK array decoded independently of the writer: base64 (RFC 4648) then zlib, as
// ParaView does, from the header [blocks, block size, last partial size, compressed sizes...].
template <class T>
std::vector<T> decode_vtk_array(const std::string& text) {
  auto decode64 = [](const std::string& s) {
    std::vector<unsigned char> out;
    std::uint32_t v = 0;
    int bits = 0;
    for (char c : s) {
      if (c == '=') break;
      const char* a = "ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz0123456789+/";
      v = v << 6 | std::uint32_t(std::strchr(a, c) - a);
      if ((bits += 6) >= 8) out.push_back(static_cast<unsigned char>(v >> (bits -= 8)));
    }
    return out;
  };
  // The header's base64 ends at its own padding, or after 4·⌈bytes/3⌉ characters.
  std::uint32_t first[3];
  const std::vector<unsigned char> h3 = decode64(text.substr(0, 16));
  std::memcpy(first, h3.data(), 12);
  const std::size_t header_bytes = 4 * (3 + first[0]), header_chars = 4 * ((header_bytes + 2) / 3);
  const std::vector<unsigned char> hb = decode64(text.substr(0, header_chars));
  std::vector<std::uint32_t> header(3 + first[0]);
  std::memcpy(header.data(), hb.data(), header_bytes);
  const std::vector<unsigned char> data = decode64(text.substr(header_chars));
  std::vector<unsigned char> raw;
  std::size_t at = 0;
  for (std::uint32_t b = 0; b < header[0]; ++b) {
    uLongf n = (b + 1 == header[0] && header[2]) ? header[2] : header[1];
    std::vector<unsigned char> block(n);
    EXPECT_EQ(uncompress(block.data(), &n, data.data() + at, header[3 + b]), Z_OK);
    raw.insert(raw.end(), block.begin(), block.begin() + std::ptrdiff_t(n));
    at += header[3 + b];
  }
  std::vector<T> v(raw.size() / sizeof(T));
  std::memcpy(v.data(), raw.data(), raw.size());
  return v;
}

// The text of the DataArray named by `tag` (its opening tag's start), trimmed.
std::string vtk_array_text(const std::string& file, const std::string& tag) {
  const auto open = file.find(tag);
  const auto start = file.find('>', open) + 1, end = file.find("</DataArray>", start);
  std::string t = file.substr(start, end - start);
  t.erase(std::remove_if(t.begin(), t.end(), [](char c) { return std::isspace(static_cast<unsigned char>(c)); }), t.end());
  return t;
}

TEST(UnionMesh, CompressedVtpDecodesToTheMeshExactly) {
  const Particle p = generate_regular_particle({}).particle;
  const TriangleMesh m = mesh_union(p, {1e-2});
  const std::string bin = mesh_to_string(m, "vtp"), ascii = mesh_to_string(m, "vtp", true);
  EXPECT_NE(bin.find("compressor=\"vtkZLibDataCompressor\""), std::string::npos);
  EXPECT_LT(bin.size() * 3, ascii.size()) << "compressed binary is the smaller";
  const std::vector<double> xyz = decode_vtk_array<double>(vtk_array_text(bin, "NumberOfComponents=\"3\""));
  ASSERT_EQ(xyz.size(), 3 * m.vertices.size());
  for (std::size_t i = 0; i < m.vertices.size(); ++i)
    for (int k = 0; k < 3; ++k) ASSERT_EQ(xyz[3 * i + std::size_t(k)], m.vertices[i][k]);
  const std::vector<std::int64_t> conn = decode_vtk_array<std::int64_t>(vtk_array_text(bin, "Name=\"connectivity\""));
  ASSERT_EQ(conn.size(), 3 * m.triangles.size());
  for (std::size_t i = 0; i < m.triangles.size(); ++i)
    for (int k = 0; k < 3; ++k) ASSERT_EQ(conn[3 * i + std::size_t(k)], m.triangles[i][k]);
  const std::vector<std::int64_t> cav = decode_vtk_array<std::int64_t>(vtk_array_text(bin, "Name=\"cavity\""));
  ASSERT_EQ(cav.size(), m.triangles.size());
  for (std::size_t i = 0; i < m.triangles.size(); ++i) EXPECT_EQ(cav[i], m.shell_cavity[m.triangle_shell[i]] ? 1 : 0);
}

TEST(UnionMesh, VtpFlagsTheCavityShells) {
  const Particle p = generate_regular_particle({}).particle;
  const std::string text = mesh_to_string(mesh_union(p, {1e-2}), "vtp");
  EXPECT_NE(text.find("Name=\"shell\""), std::string::npos);
  EXPECT_NE(text.find("Name=\"cavity\""), std::string::npos);
}
