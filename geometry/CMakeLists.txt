# qsphere::geometry — the particle model and everything measured on it, in rooms (README.md), one
# static library each, layered base → model → arrangement → rays → union → statistics → mesh,
# export. Embree and CGAL are private to the rooms that use them: no public header includes them.
find_package(PkgConfig REQUIRED)
find_package(ZLIB REQUIRED)  # compressed VTK XML (mesh/vtk_binary.cpp)
pkg_check_modules(stb REQUIRED IMPORTED_TARGET stb)

# base: errors, names, the counter RNG, whole files, JSON text, the version; what dem/ links instead of
# borrowing headers.
configure_file(base/version.hpp.in ${CMAKE_CURRENT_BINARY_DIR}/include/geometry/base/version.hpp @ONLY)
add_library(qsphere_base STATIC base/files.cpp base/csv_table.cpp base/json_text.cpp)
add_library(qsphere::base ALIAS qsphere_base)
target_include_directories(qsphere_base PUBLIC ${PROJECT_SOURCE_DIR} ${CMAKE_CURRENT_BINARY_DIR}/include)
target_link_libraries(qsphere_base PUBLIC nlohmann_json::nlohmann_json)
# Small files and messages: the parser at -O1 (a second less to compile than -O3).
set_source_files_properties(base/json_text.cpp PROPERTIES COMPILE_OPTIONS -O1)

# One room: a static library of the sources in geometry/ROOM, a unity build.
# OPT: the optimisation level where the room's code is not the hot loop of any measured command
# (docs/development.md: build time).
function(qsphere_room room)
  cmake_parse_arguments(ARG "" "OPT" "SOURCES;PUBLIC;PRIVATE" ${ARGN})
  list(TRANSFORM ARG_SOURCES PREPEND ${room}/)
  add_library(qsphere_${room} STATIC ${ARG_SOURCES})
  add_library(qsphere::${room} ALIAS qsphere_${room})
  target_link_libraries(qsphere_${room} PUBLIC qsphere_base ${ARG_PUBLIC} PRIVATE ${ARG_PRIVATE})
  set_target_properties(qsphere_${room} PROPERTIES UNITY_BUILD ON UNITY_BUILD_MODE BATCH UNITY_BUILD_BATCH_SIZE 0)
  if(ARG_OPT)
    target_compile_options(qsphere_${room} PRIVATE ${ARG_OPT})
  endif()
endfunction()

# The rooms are defined in compile-time order, not in layer order (the layers are the PUBLIC
# links): Ninja 1.11 (Debian 12) starts the units that are ready in the order they are defined,
# and a 20 s unit started last leaves one of the two cores idle at the end of a cold build. This
# order (the two longest first, the short ones last) and the top level's (the engine, the
# commands, the optimiser, then geometry) pack the measured unit times best on two cores
# (docs/development.md: build time).
qsphere_room(mesh OPT -O1 SOURCES surface_mesh.cpp sphere_hull.cpp mesh_check.cpp mesh_file.cpp mesh_integrals.cpp vtk_binary.cpp
  triangle_measures.cpp
  PUBLIC qsphere_statistics PRIVATE CGAL::CGAL ZLIB::ZLIB)
qsphere_room(statistics SOURCES depth_profile.cpp exact_statistics.cpp mass_properties.cpp support.cpp support_statistics.cpp statistics_json.cpp
  PUBLIC qsphere_union GSL::gsl)
# Real shapes (the solids `fit` starts from: other tools' mesh files and voxel images, the exact overlap of a union
# with them). Defined third: a 10 s unit started last leaves a core idle.
qsphere_room(shape OPT -O3 SOURCES solid_mesh.cpp mesh_reader.cpp voxel_image.cpp triangle_union_area.cpp
  union_solid_overlap.cpp shape_distances.cpp
  PUBLIC qsphere_mesh PRIVATE ZLIB::ZLIB)
qsphere_room(rays SOURCES radial_depth.cpp deepest_point.cpp
  PUBLIC qsphere_arrangement TBB::tbb PRIVATE embree)
qsphere_room(arrangement SOURCES sphere_intersection.cpp circle_constraints.cpp sphere_neighbours.cpp
  sphere_adjacency.cpp patch_integral.cpp
  PUBLIC qsphere_model TBB::tbb PRIVATE CGAL::CGAL GSL::gsl)
qsphere_room(model OPT -O1 SOURCES particle.cpp particle_io.cpp clump_io.cpp direction_lines.cpp sphere_grid.cpp
  regular_particle.cpp
  PUBLIC Eigen3::Eigen nlohmann_json::nlohmann_json)
qsphere_room(union SOURCES outer_surface.cpp union_faces.cpp particle_geometry.cpp
  PUBLIC qsphere_rays PRIVATE embree)
qsphere_room(export OPT -O1 SOURCES clump_export.cpp render.cpp
  PUBLIC qsphere_statistics PRIVATE embree PkgConfig::stb)
# RayCaster::Impl holds types of the file's anonymous namespace, which GCC flags inside a unity
# file (-Wsubobject-linkage); it compiles alone.
set_source_files_properties(rays/radial_depth.cpp PROPERTIES SKIP_UNITY_BUILD_INCLUSION ON)
# CGAL's regular triangulation (13 s at -O3) alone, so the rest of the room does not parse CGAL;
# it runs once per particle (milliseconds at N = 300).
set_source_files_properties(arrangement/sphere_adjacency.cpp PROPERTIES SKIP_UNITY_BUILD_INCLUSION ON COMPILE_OPTIONS -O1)

# The whole of geometry, for the programs and the Python module.
add_library(qsphere_geometry INTERFACE)
add_library(qsphere::geometry ALIAS qsphere_geometry)
target_link_libraries(qsphere_geometry INTERFACE qsphere_mesh qsphere_export)
