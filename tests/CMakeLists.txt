# Tests (GoogleTest through ctest) and benchmarks (built, not run by ctest).
include(GoogleTest)

# One test program per module, mirroring the source tree, each test labelled by what it needs
# (ctest -L unit, cli, process, python, mpi, slow; -LE 'slow|mpi' for a quick pass): unit tests
# call the libraries; cli tests run the built program; process tests signal and kill it; slow
# ones run whole studies or install; mpi ones run mpirun.
find_package(ZLIB REQUIRED)
function(qsphere_test_program name label)
  add_executable(${name} ${ARGN})
  target_include_directories(${name} PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/support ${CMAKE_CURRENT_SOURCE_DIR}/cli)
  target_link_libraries(${name} PRIVATE qsphere_study qsphere::geometry qsphere::optimize qsphere::dem qsphere_cli_support
                        GTest::gtest_main GSL::gsl TBB::tbb ZLIB::ZLIB)
  target_compile_definitions(${name} PRIVATE
    QSPHERE_DATA_DIR="${PROJECT_SOURCE_DIR}/data"
    QSPHERE_SOURCE_DIR="${PROJECT_SOURCE_DIR}"
    QSPHERE_BIN="$<TARGET_FILE:qsphere>")
  add_dependencies(${name} qsphere)
  gtest_discover_tests(${name} DISCOVERY_TIMEOUT 60 PROPERTIES LABELS ${label})
endfunction()

qsphere_test_program(qsphere_geometry_tests unit
  geometry/test_particle_io.cpp geometry/test_sphere_grid.cpp geometry/test_regular_particle.cpp
  geometry/test_radial_depth.cpp geometry/test_deepest_point.cpp geometry/test_depth_profile.cpp
  geometry/test_exact_statistics.cpp geometry/test_surface_mesh.cpp geometry/test_clump_export.cpp
  geometry/test_support.cpp geometry/test_union_mass.cpp geometry/test_clump_io.cpp geometry/test_kernels.cpp geometry/test_mesh_file.cpp geometry/test_render.cpp
  geometry/test_patch_arrangement.cpp geometry/test_solid_mesh.cpp geometry/test_triangle_union_area.cpp
  geometry/test_union_solid_overlap.cpp geometry/test_voxel_image.cpp geometry/test_shape_distances.cpp)
# test_mesh_file.cpp compares the mesh files with CGAL's own writers; test_solid_mesh.cpp reads
# other tools' meshes (the shape room, not yet in qsphere::geometry).
target_link_libraries(qsphere_geometry_tests PRIVATE CGAL::CGAL qsphere::shape)
qsphere_test_program(qsphere_dem_tests unit
  dem/test_dem.cpp dem/test_scene.cpp dem/test_realisation_statistics.cpp dem/test_time_step.cpp dem/test_impact_files.cpp)
qsphere_test_program(qsphere_optimize_tests unit
  optimize/test_optimize.cpp optimize/test_contact_term.cpp optimize/test_single_contact.cpp
  optimize/test_direction_cells.cpp optimize/test_shape_checkpoint.cpp optimize/test_top_two.cpp optimize/test_solid_fit.cpp)
target_link_libraries(qsphere_optimize_tests PRIVATE qsphere::fit)
qsphere_test_program(qsphere_study_tests unit
  study/test_study_plan.cpp study/test_study_realisations.cpp study/test_library_api.cpp study/test_study_drivers.cpp)
qsphere_test_program(qsphere_cli_tests cli cli/test_cli.cpp cli/test_interface.cpp cli/test_fit.cpp)
qsphere_test_program(qsphere_process_tests process cli/test_processes.cpp)
qsphere_test_program(qsphere_study_run_tests slow study/test_study_runs.cpp)

# qsphere under mpirun against one process (tests/mpi/test_mpi.cpp), when built with MPI. Under the
# sanitizers LeakSanitizer would report OpenMPI's own start-up allocations (some 3000 blocks
# that MPI_Finalize does not free), so these runs keep AddressSanitizer's other checks only.
if(MPI_CXX_FOUND AND MPIEXEC_EXECUTABLE)
  add_executable(qsphere_mpi_tests mpi/test_mpi.cpp)
  target_include_directories(qsphere_mpi_tests PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/support)
  target_link_libraries(qsphere_mpi_tests PRIVATE qsphere::geometry nlohmann_json::nlohmann_json GTest::gtest_main)
  target_compile_definitions(qsphere_mpi_tests PRIVATE
    QSPHERE_DATA_DIR="${PROJECT_SOURCE_DIR}/data"
    QSPHERE_BIN="$<TARGET_FILE:qsphere>"
    QSPHERE_MPIEXEC="${MPIEXEC_EXECUTABLE}")
  add_dependencies(qsphere_mpi_tests qsphere)
  gtest_discover_tests(qsphere_mpi_tests DISCOVERY_TIMEOUT 60 PROPERTIES TIMEOUT 1500 LABELS mpi
    ENVIRONMENT "ASAN_OPTIONS=detect_leaks=0:abort_on_error=0:exitcode=23")
endif()

# The docs' generated command-line reference is current, and the installed program works from
# its prefix.
add_test(NAME Docs.CliReferenceIsCurrent COMMAND bash ${PROJECT_SOURCE_DIR}/tools/cli_reference $<TARGET_FILE:qsphere> --check)
set_tests_properties(Docs.CliReferenceIsCurrent PROPERTIES LABELS cli)
if(QSPHERE_BUILD_PYTHON)
  set(qsphere_install_python ${Python_EXECUTABLE})
endif()
add_test(NAME Install.InstalledProgramFindsItsDataAndModule
         COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/install_check.sh ${PROJECT_BINARY_DIR} "${qsphere_install_python}")
set_tests_properties(Install.InstalledProgramFindsItsDataAndModule PROPERTIES LABELS slow)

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
    set_tests_properties(Python.${name} PROPERTIES TIMEOUT 600 LABELS python
      ENVIRONMENT "PYTHONPATH=${PROJECT_BINARY_DIR}/python;QSPHERE_EXE=$<TARGET_FILE:qsphere>;QSPHERE_DATA=${PROJECT_SOURCE_DIR}/data;QSPHERE_SOURCE=${PROJECT_SOURCE_DIR};QSPHERE_EXAMPLES=${PROJECT_SOURCE_DIR}/tools/examples;PYTHONDONTWRITEBYTECODE=1")
  endforeach()
endif()
