# qsphere_study — what the commands and the Python module drive: the optimisation run
# (particle_optimize), scene → engine options (scene_impact), the support record (support_report);
# and the study: the plan runner (study_plan) and its MPI ranks (mpi_ranks), the report, the
# realisations, the Pareto front, the comparisons of impact ensembles.
add_library(qsphere_study STATIC particle_optimize.cpp scene_impact.cpp support_report.cpp study_plan.cpp mpi_ranks.cpp
  study_report.cpp study_realisations.cpp impact_comparison.cpp pareto.cpp shape_fit.cpp)
target_include_directories(qsphere_study PUBLIC ${PROJECT_SOURCE_DIR})
target_compile_definitions(qsphere_study PRIVATE QSPHERE_DATA_DIR="${PROJECT_SOURCE_DIR}/data")
target_link_libraries(qsphere_study PUBLIC qsphere_cli_support qsphere::geometry qsphere::optimize qsphere::fit qsphere::dem GSL::gsl TBB::tbb)
set_target_properties(qsphere_study PROPERTIES UNITY_BUILD ON UNITY_BUILD_MODE BATCH UNITY_BUILD_BATCH_SIZE 0)
# Orchestration: the steps' work is in the libraries (-O0: 1.4 s less to compile than -O1).
target_compile_options(qsphere_study PRIVATE -O0)
if(MPI_CXX_FOUND)
  # mpi.h stays inside mpi_ranks.cpp; everything else sees the plain header.
  set_source_files_properties(mpi_ranks.cpp PROPERTIES COMPILE_DEFINITIONS QSPHERE_WITH_MPI SKIP_UNITY_BUILD_INCLUSION ON)
  target_link_libraries(qsphere_study PRIVATE MPI::MPI_CXX)
endif()
