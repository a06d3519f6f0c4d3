// The mesh files' ASCII formats against CGAL 5.5's own writers, byte for byte: mesh_file.cpp
// lays them out without CGAL's I/O headers, and the files must stay what CGAL wrote before.
// Particle frame, units of R.
#include <CGAL/Exact_predicates_inexact_constructions_kernel.h>
#include <CGAL/Surface_mesh.h>
#include <CGAL/boost/graph/IO/OBJ.h>
#include <CGAL/boost/graph/IO/OFF.h>
#include <CGAL/boost/graph/IO/PLY.h>
#include <CGAL/boost/graph/IO/STL.h>
#include <gtest/gtest.h>

#include <algorithm>
#include <sstream>
#include <string>
#include <vector>

#include "geometry/mesh/mesh_file.hpp"
#include "geometry/mesh/surface_mesh.hpp"
#include "test_support.hpp"

namespace {

using qsphere::TriangleMesh;
using K = CGAL::Exact_predicates_inexact_constructions_kernel;
using Mesh = CGAL::Surface_mesh<K::Point_3>;

std::string cgal_text(const TriangleMesh& m, const std::string& ext) {
  Mesh sm;
  std::vector<Mesh::Vertex_index> v;
  for (const auto& p : m.vertices) v.push_back(sm.add_vertex(K::Point_3(p.x(), p.y(), p.z())));
  for (const auto& t : m.triangles) EXPECT_NE(sm.add_face(v[t[0]], v[t[1]], v[t[2]]), Mesh::null_face());
  std::ostringstream o;
  const auto np = CGAL::parameters::stream_precision(17).use_binary_mode(false);
  bool ok = false;
  if (ext == "off") ok = CGAL::IO::write_OFF(o, sm, np);
  if (ext == "obj") ok = CGAL::IO::write_OBJ(o, sm, np);
  if (ext == "ply") ok = CGAL::IO::write_PLY(o, sm, np);
  if (ext == "stl") ok = CGAL::IO::write_STL(o, sm, np);
  EXPECT_TRUE(ok) << ext;
  return o.str();
}

void expect_cgal_bytes(const TriangleMesh& m, const char* what) {
  ASSERT_GT(m.triangles.size(), 100u) << what;
  for (const char* ext : {"off", "obj", "ply", "stl"}) {
    const std::string ours = qsphere::mesh_to_string(m, ext), cgal = cgal_text(m, ext);
    ASSERT_EQ(ours.size(), cgal.size()) << what << " " << ext;
    EXPECT_TRUE(ours == cgal) << what << " " << ext << ": first difference at byte "
                              << std::mismatch(ours.begin(), ours.end(), cgal.begin()).first - ours.begin();
  }
}

}  // namespace

TEST(MeshFile, AsciiFormatsAreCgalWritersBytes) {
  // A radial graph (two overlapping balls, a crease circle) and a union with two shells and a
  // concentric ball (nothing of the inner ball shows): both meshers' triangle orders.
  expect_cgal_bytes(qsphere::mesh_outer_surface(qsphere::test::make_particle({{0.2, 0, 0, 0.8}, {-0.2, 0, 0, 0.8}}), {1e-2}),
                    "outer surface");
  expect_cgal_bytes(qsphere::mesh_union(qsphere::test::make_particle({{0, 0, 0, 0.5}, {0.6, 0, 0, 0.5}, {3, 0, 0, 0.4}, {3, 0, 0, 0.2}}),
                                        {3e-3}),
                    "union of two pieces");
  expect_cgal_bytes(qsphere::mesh_union(qsphere::test::random_particle(7, 60, 0.2, 0.5), {3e-3}), "random clump");
}
