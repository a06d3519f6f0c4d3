# qsphere::geometry — particle model, grids, exact radial depth (Embree), depth statistics.
# Embree and CGAL are private: no public header includes them.
configure_file(version.hpp.in ${CMAKE_CURRENT_BINARY_DIR}/include/geometry/version.hpp @ONLY)

find_package(PkgConfig REQUIRED)
find_package(ZLIB REQUIRED)  # compressed VTK XML (vtk_binary.cpp)
pkg_check_modules(stb REQUIRED IMPORTED_TARGET stb)

add_library(qsphere_geometry
  particle.cpp
  particle_io.cpp
  clump_io.cpp
  sphere_grid.cpp
  sphere_grid_hull.cpp
  regular_particle.cpp
  radial_depth.cpp
  deepest_point.cpp
  direction_lines.cpp
  depth_profile.cpp
  sphere_neighbours.cpp
  power_adjacency.cpp
  sphere_intersection.cpp
  circle_constraints.cpp
  outer_surface.cpp
  union_faces.cpp
  patch_integral.cpp
  particle_geometry.cpp
  exact_statistics.cpp
  support.cpp
  surface_mesh_build.cpp
  surface_mesh_cgal.cpp
  mesh_integrals.cpp
  clump_export.cpp
  render.cpp
  statistics_json.cpp
  vtk_binary.cpp
)
add_library(qsphere::geometry ALIAS qsphere_geometry)
target_include_directories(qsphere_geometry PUBLIC
  ${PROJECT_SOURCE_DIR} ${CMAKE_CURRENT_BINARY_DIR}/include)
target_link_libraries(qsphere_geometry
  PUBLIC Eigen3::Eigen nlohmann_json::nlohmann_json TBB::tbb GSL::gsl
  PRIVATE embree CGAL::CGAL PkgConfig::stb ZLIB::ZLIB)
# Two unity groups, each about 40 s cold at -O3 on the 2-core machine (the meshing files share
# their CGAL headers; the rest share Eigen, TBB, JSON and Embree): 75 s → ~50 s for this target.
set_target_properties(qsphere_geometry PROPERTIES UNITY_BUILD ON UNITY_BUILD_MODE GROUP)
set_source_files_properties(surface_mesh_cgal.cpp surface_mesh_build.cpp mesh_integrals.cpp clump_export.cpp vtk_binary.cpp
  PROPERTIES UNITY_GROUP meshing)
set_source_files_properties(particle.cpp particle_io.cpp sphere_grid.cpp sphere_grid_hull.cpp regular_particle.cpp
  deepest_point.cpp direction_lines.cpp depth_profile.cpp sphere_neighbours.cpp sphere_intersection.cpp circle_constraints.cpp outer_surface.cpp union_faces.cpp
  patch_integral.cpp particle_geometry.cpp exact_statistics.cpp support.cpp render.cpp statistics_json.cpp PROPERTIES UNITY_GROUP surface)
# RayCaster::Impl holds types of the file's anonymous namespace, which GCC flags inside a unity
# file (-Wsubobject-linkage); it compiles alone (3.5 s).
set_source_files_properties(radial_depth.cpp PROPERTIES SKIP_UNITY_BUILD_INCLUSION ON)
