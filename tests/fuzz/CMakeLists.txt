# qsphere's libFuzzer targets: a project of its own, built with clang (tools/test fuzz), so the
# main build stays with g++. Each target compiles only the parser it exercises, instrumented for
# coverage with AddressSanitizer and UndefinedBehaviorSanitizer; no Embree or CGAL is needed.
cmake_minimum_required(VERSION 3.25)
project(qsphere_fuzz LANGUAGES CXX)
set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
if(NOT CMAKE_CXX_COMPILER_ID STREQUAL "Clang")
  message(FATAL_ERROR "the fuzz targets need clang's libFuzzer: configure with CXX=clang++")
endif()
find_program(CCACHE_PROGRAM ccache)
if(CCACHE_PROGRAM)
  set(CMAKE_CXX_COMPILER_LAUNCHER ${CCACHE_PROGRAM})
endif()
get_filename_component(QSPHERE_ROOT ${CMAKE_CURRENT_SOURCE_DIR}/../.. ABSOLUTE)

find_package(Eigen3 3.3 REQUIRED NO_MODULE)
find_package(nlohmann_json 3 REQUIRED)
find_package(tomlplusplus REQUIRED)
find_package(TBB REQUIRED)
find_package(GSL REQUIRED)

set(san -fsanitize=address,undefined -fno-sanitize-recover=undefined -fno-omit-frame-pointer)
add_compile_options(-g -O1 -ffp-contract=off -fsanitize=fuzzer-no-link ${san})
add_link_options(-fsanitize=fuzzer ${san})
include_directories(${QSPHERE_ROOT})

add_library(fuzz_geometry STATIC ${QSPHERE_ROOT}/geometry/model/particle.cpp ${QSPHERE_ROOT}/geometry/model/particle_io.cpp
  ${QSPHERE_ROOT}/geometry/model/direction_lines.cpp ${QSPHERE_ROOT}/geometry/model/clump_io.cpp
  ${QSPHERE_ROOT}/geometry/base/json_text.cpp)
target_link_libraries(fuzz_geometry PUBLIC Eigen3::Eigen nlohmann_json::nlohmann_json)
add_library(fuzz_dem STATIC ${QSPHERE_ROOT}/dem/viscoelastic.cpp ${QSPHERE_ROOT}/dem/impact.cpp
  ${QSPHERE_ROOT}/dem/ensemble.cpp ${QSPHERE_ROOT}/dem/scene.cpp ${QSPHERE_ROOT}/dem/impact_table.cpp
  ${QSPHERE_ROOT}/dem/single_contact.cpp ${QSPHERE_ROOT}/dem/realisation_statistics.cpp ${QSPHERE_ROOT}/dem/time_step.cpp)
target_link_libraries(fuzz_dem PUBLIC Eigen3::Eigen TBB::tbb GSL::gsl tomlplusplus::tomlplusplus)
add_library(fuzz_optimize STATIC ${QSPHERE_ROOT}/optimize/shape_checkpoint.cpp ${QSPHERE_ROOT}/geometry/base/json_text.cpp)
target_link_libraries(fuzz_optimize PUBLIC nlohmann_json::nlohmann_json)

foreach(t particle directions clumps)
  add_executable(fuzz_${t} fuzz_${t}.cpp)
  target_link_libraries(fuzz_${t} PRIVATE fuzz_geometry)
endforeach()
foreach(t scene orientations)
  add_executable(fuzz_${t} fuzz_${t}.cpp)
  target_link_libraries(fuzz_${t} PRIVATE fuzz_dem)
endforeach()
add_library(fuzz_shape STATIC ${QSPHERE_ROOT}/geometry/shape/mesh_reader.cpp ${QSPHERE_ROOT}/geometry/shape/voxel_image.cpp
  ${QSPHERE_ROOT}/geometry/base/files.cpp)
find_package(ZLIB REQUIRED)
target_link_libraries(fuzz_shape PUBLIC Eigen3::Eigen ZLIB::ZLIB)
foreach(t mesh voxel)
  add_executable(fuzz_${t} fuzz_${t}.cpp)
  target_link_libraries(fuzz_${t} PRIVATE fuzz_shape)
endforeach()
add_executable(fuzz_checkpoint fuzz_checkpoint.cpp)
target_link_libraries(fuzz_checkpoint PRIVATE fuzz_optimize Eigen3::Eigen)
