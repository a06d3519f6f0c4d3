# The qsphere command: main and the subcommands. The plumbing the commands share (CSV tables,
# progress, signals, stdout) is a small library; the drivers and the study are another
# (tools/study/).
add_library(qsphere_cli_support STATIC cli_support.cpp)
target_include_directories(qsphere_cli_support PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(qsphere_cli_support PUBLIC qsphere::base nlohmann_json::nlohmann_json TBB::tbb)
add_subdirectory(study)

add_executable(qsphere main.cpp cmd_generate.cpp cmd_rho.cpp cmd_profile.cpp cmd_geometry.cpp cmd_bench.cpp cmd_optimize.cpp cmd_table1.cpp
  cmd_impact.cpp cmd_bench_dem.cpp cmd_support.cpp
  cmd_render.cpp cmd_reproduce.cpp cmd_pareto.cpp cmd_compare.cpp cmd_fit.cpp)
target_compile_definitions(qsphere PRIVATE QSPHERE_DATA_DIR="${PROJECT_SOURCE_DIR}/data")
target_include_directories(qsphere PRIVATE ${PROJECT_SOURCE_DIR})
target_link_libraries(qsphere PRIVATE qsphere_study qsphere_cli_support qsphere::geometry qsphere::optimize qsphere::dem CLI11::CLI11 TBB::tbb)
# Most of these files include CLI11 2.1 (header-only, no precompiled mode) and nlohmann-json: one
# unity file parses them once (docs/development.md: build time).
set_target_properties(qsphere PROPERTIES UNITY_BUILD ON UNITY_BUILD_BATCH_SIZE 0)
# Option parsing and file writing, not a hot loop (the work is in the libraries): -O0, 3 s less
# to compile than -O1, a third less than -O3 (docs/development.md: build time).
target_compile_options(qsphere PRIVATE -O0)
target_compile_options(qsphere_cli_support PRIVATE -O1)

# cmake --install: the program in bin/, its data and plotting scripts in share/qsphere/ (found
# beside the binary: tools/study/data_dir.hpp), so the installed program outlives the source tree.
install(TARGETS qsphere RUNTIME DESTINATION bin)
install(DIRECTORY ${PROJECT_SOURCE_DIR}/data/ DESTINATION share/qsphere/data
        PATTERN fuzz EXCLUDE PATTERN invalid EXCLUDE PATTERN hard EXCLUDE)
install(FILES plot_study.py plot_accuracy.py DESTINATION share/qsphere/tools)
