# qsphere: randomly shaped quasi-spherical multi-sphere particles — geometry, optimisation, DEM.
cmake_minimum_required(VERSION 3.25)
project(qsphere VERSION 0.1.0 LANGUAGES CXX)

set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)
if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()

find_program(CCACHE_PROGRAM ccache)
if(CCACHE_PROGRAM)
  set(CMAKE_CXX_COMPILER_LAUNCHER ${CCACHE_PROGRAM})
endif()

option(QSPHERE_BUILD_TESTS "Build the tests" ON)
option(QSPHERE_BUILD_BENCHMARKS "Build the Google Benchmark programs" ON)
option(QSPHERE_BUILD_PYTHON "Build the Python module qsphere (build/python/)" ON)
# MPI (Debian's OpenMPI, libopenmpi-dev) spreads impact, reproduce and pareto over the ranks of
# `mpirun`/`srun` (tools/study/mpi_ranks.hpp); without it qsphere is one process, as it was.
option(QSPHERE_MPI "Use MPI when it is found" ON)
# The libraries are static and also linked into the Python module (a shared object).
set(CMAKE_POSITION_INDEPENDENT_CODE ON)

# No FMA contraction: the exact ray caster and the brute-force reference evaluate the same
# expressions and must round identically wherever the compiler inlines them.
add_compile_options(-Wall -Wextra -Wpedantic -ffp-contract=off)
# CGAL's exact number types here are GMP's (mpq_class, Mpzf); without this CGAL also parses
# Boost.Multiprecision, which none of our kernels uses (1 s per CGAL unit). Set for every
# directory, so the tests see the CGAL configuration the libraries do.
add_compile_definitions(CGAL_DO_NOT_USE_BOOST_MP)

find_package(embree 3 REQUIRED)
find_package(CGAL REQUIRED)
find_package(Eigen3 3.3 REQUIRED NO_MODULE)
find_package(GSL REQUIRED)
find_package(TBB REQUIRED)
find_package(nlohmann_json 3 REQUIRED)
find_package(CLI11 REQUIRED)
find_package(tomlplusplus REQUIRED)
if(QSPHERE_MPI)
  set(MPI_CXX_SKIP_MPICXX ON)  # the C API only (no deprecated C++ bindings)
  find_package(MPI COMPONENTS CXX QUIET)
endif()
if(MPI_CXX_FOUND)
  message(STATUS "qsphere: MPI ${MPI_CXX_VERSION} (${MPIEXEC_EXECUTABLE})")
else()
  message(STATUS "qsphere: without MPI (install libopenmpi-dev for mpirun runs)")
endif()

# In the order that packs a cold build's units best on two cores (Ninja starts ready units in the
# order they are defined; see geometry/CMakeLists.txt), not in the order they depend on each other.
add_subdirectory(dem)
add_subdirectory(tools)
add_subdirectory(optimize)
add_subdirectory(geometry)
if(QSPHERE_BUILD_PYTHON)
  # Debian's /usr/bin/python3 (the python3 first on PATH may be another build, without numpy).
  if(NOT DEFINED Python_EXECUTABLE AND EXISTS /usr/bin/python3)
    set(Python_EXECUTABLE /usr/bin/python3)
  endif()
  find_package(Python 3 REQUIRED COMPONENTS Interpreter Development.Module)
  add_subdirectory(tools/python)
endif()

if(QSPHERE_BUILD_TESTS)
  enable_testing()
  find_package(GTest REQUIRED)
  add_subdirectory(tests)
endif()
