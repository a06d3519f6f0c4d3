# qsphere::optimize — heuristic random optimisation and the statistically-similar-particle problem.
add_library(qsphere_optimize heuristic_random.cpp shape_problem.cpp shape_optimizer.cpp)
add_library(qsphere::optimize ALIAS qsphere_optimize)
target_include_directories(qsphere_optimize PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(qsphere_optimize PUBLIC qsphere::geometry GSL::gsl)
