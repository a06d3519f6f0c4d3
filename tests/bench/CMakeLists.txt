# Google Benchmark programs: built by default, run by hand (never by ctest).
find_package(benchmark REQUIRED)
add_executable(bench_radial_depth bench_radial_depth.cpp)
target_link_libraries(bench_radial_depth PRIVATE qsphere::geometry benchmark::benchmark TBB::tbb)
add_executable(bench_optimize bench_optimize.cpp)
target_link_libraries(bench_optimize PRIVATE qsphere::optimize benchmark::benchmark GSL::gsl)
target_compile_definitions(bench_optimize PRIVATE QSPHERE_DATA_DIR="${PROJECT_SOURCE_DIR}/data")
add_executable(bench_dem bench_dem.cpp)
target_link_libraries(bench_dem PRIVATE qsphere::dem qsphere::geometry benchmark::benchmark)
