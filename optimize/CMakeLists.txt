# qsphere::optimize — heuristic random optimisation, the statistically-similar-particle problem and
# the contact statistics it can aim at (support regions with dem's single-contact predictions).
# The drivers the CLI and the Python module share are in the study library (tools/study/).
add_library(qsphere_optimize direction_cells.cpp heuristic_random.cpp shape_problem.cpp shape_optimizer.cpp shape_checkpoint.cpp contact_statistics.cpp contact_term.cpp)
add_library(qsphere::optimize ALIAS qsphere_optimize)
target_include_directories(qsphere_optimize PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(qsphere_optimize PUBLIC qsphere::geometry qsphere::dem GSL::gsl)
set_target_properties(qsphere_optimize PROPERTIES UNITY_BUILD ON UNITY_BUILD_MODE BATCH UNITY_BUILD_BATCH_SIZE 0)
# -O2: 1.4 s less to compile than -O3 and the same evaluations per second (3000 at N = 160,
# 11 paired runs: wall ratio 0.997); the exact statistics stay -O3 (at -O2 profile --exact is 19 %
# slower).
target_compile_options(qsphere_optimize PRIVATE -O2)
# Fitting balls to real shapes (meshes): `qsphere fit`, through the study library.
add_library(qsphere_fit STATIC solid_fit.cpp)
add_library(qsphere::fit ALIAS qsphere_fit)
target_link_libraries(qsphere_fit PUBLIC qsphere_optimize qsphere::shape)
target_compile_options(qsphere_fit PRIVATE -O2)
