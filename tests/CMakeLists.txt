# Tests (GoogleTest through ctest) and benchmarks (built, not run by ctest).
include(GoogleTest)

add_executable(qsphere_tests
  test_particle_io.cpp
  test_sphere_grid.cpp
  test_regular_particle.cpp
  test_radial_depth.cpp
  test_deepest_point.cpp
  test_depth_profile.cpp
  test_exact_statistics.cpp
  test_surface_mesh.cpp
  test_clump_export.cpp
  test_optimize.cpp
  test_dem.cpp
  test_scene.cpp
  test_cli.cpp
  test_library_api.cpp
  test_study_plan.cpp
  test_support.cpp
  test_single_contact.cpp
  test_contact_term.cpp
  test_realisation_statistics.cpp
  test_study_realisations.cpp
  test_union_mass.cpp
  test_clump_io.cpp
  test_time_step.cpp
  test_interface.cpp
)
target_include_directories(qsphere_tests PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
find_package(ZLIB REQUIRED)
target_link_libraries(qsphere_tests PRIVATE qsphere_study qsphere::geometry qsphere::optimize qsphere::dem qsphere_cli_support GTest::gtest_main GSL::gsl TBB::tbb ZLIB::ZLIB)
target_compile_definitions(qsphere_tests PRIVATE
  QSPHERE_DATA_DIR="${PROJECT_SOURCE_DIR}/data"
  QSPHERE_SOURCE_DIR="${PROJECT_SOURCE_DIR}"
  QSPHERE_BIN="$<TARGET_FILE:qsphere>")
add_dependencies(qsphere_tests qsphere)
gtest_discover_tests(qsphere_tests DISCOVERY_TIMEOUT 60)

# qsphere under mpirun against one process (tests/test_mpi.cpp), when built with MPI. Under the
# sanitizers LeakSanitizer would report OpenMPI's own start-up allocations (some 3000 blocks
# that MPI_Finalize does not free), so these runs keep AddressSanitizer's other checks only.
if(MPI_CXX_FOUND AND MPIEXEC_EXECUTABLE)
  add_executable(qsphere_mpi_tests test_mpi.cpp)
  target_include_directories(qsphere_mpi_tests PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
  target_link_libraries(qsphere_mpi_tests PRIVATE qsphere::geometry nlohmann_json::nlohmann_json GTest::gtest_main)
  target_compile_definitions(qsphere_mpi_tests PRIVATE
    QSPHERE_DATA_DIR="${PROJECT_SOURCE_DIR}/data"
    QSPHERE_BIN="$<TARGET_FILE:qsphere>"
    QSPHERE_MPIEXEC="${MPIEXEC_EXECUTABLE}")
  add_dependencies(qsphere_mpi_tests qsphere)
  gtest_discover_tests(qsphere_mpi_tests DISCOVERY_TIMEOUT 60 PROPERTIES TIMEOUT 1500
    ENVIRONMENT "ASAN_OPTIONS=detect_leaks=0:abort_on_error=0:exitcode=23")
endif()

# The docs' generated command-line reference is current, and the installed program works from
# its prefix.
add_test(NAME Docs.CliReferenceIsCurrent COMMAND bash ${PROJECT_SOURCE_DIR}/tools/cli_reference $<TARGET_FILE:qsphere> --check)
if(QSPHERE_BUILD_PYTHON)
  set(qsphere_install_python ${Python_EXECUTABLE})
endif()
add_test(NAME Install.InstalledProgramFindsItsDataAndModule
         COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/install_check.sh ${PROJECT_BINARY_DIR} "${qsphere_install_python}")

if(QSPHERE_BUILD_BENCHMARKS)
  add_subdirectory(bench)
endif()

# The Python module's tests (pytest from Debian), one ctest per file so that -j2 runs two at once.
# They run the qsphere command beside the module on the same inputs.
if(QSPHERE_BUILD_PYTHON)
  file(GLOB qsphere_python_tests CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/python/test_*.py)
  foreach(t ${qsphere_python_tests})
    get_filename_component(name ${t} NAME_WE)
    add_test(NAME Python.${name}
             COMMAND ${Python_EXECUTABLE} -m pytest -q -p no:cacheprovider ${t})
    set_tests_properties(Python.${name} PROPERTIES TIMEOUT 600
      ENVIRONMENT "PYTHONPATH=${PROJECT_BINARY_DIR}/python;QSPHERE_EXE=$<TARGET_FILE:qsphere>;QSPHERE_DATA=${PROJECT_SOURCE_DIR}/data;QSPHERE_SOURCE=${PROJECT_SOURCE_DIR};QSPHERE_EXAMPLES=${PROJECT_SOURCE_DIR}/tools/examples;PYTHONDONTWRITEBYTECODE=1")
  endforeach()
endif()
