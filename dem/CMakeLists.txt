# qsphere::dem — rigid multi-sphere normal impacts on a wall (the paper's section 4).
# Depends on Eigen, TBB, GSL, toml++, nlohmann-json and geometry's base (errors, names, the counter
# RNG): never on Embree or CGAL, nor on the rest of geometry.
add_library(qsphere_dem
  viscoelastic.cpp
  impact.cpp
  ensemble.cpp
  scene.cpp
  impact_table.cpp
  single_contact.cpp
  realisation_statistics.cpp
  impact_summary.cpp
  time_step.cpp
  two_sample.cpp
)
add_library(qsphere::dem ALIAS qsphere_dem)
target_include_directories(qsphere_dem PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(qsphere_dem
  PUBLIC qsphere::base Eigen3::Eigen TBB::tbb nlohmann_json::nlohmann_json
  PRIVATE GSL::gsl tomlplusplus::tomlplusplus)
# Build time (docs/development.md): the engine's step loop (impact.cpp) and the per-impact
# prediction (single_contact.cpp) and the impacts.csv writer (impact_table.cpp: 10⁵ rows, serial) at -O3,
# each alone; the set-up, statistics and summary code at -O1
# in one unity file.
set_target_properties(qsphere_dem PROPERTIES UNITY_BUILD ON UNITY_BUILD_MODE BATCH UNITY_BUILD_BATCH_SIZE 0)
target_compile_options(qsphere_dem PRIVATE -O1)
set_source_files_properties(impact.cpp single_contact.cpp impact_table.cpp PROPERTIES SKIP_UNITY_BUILD_INCLUSION ON COMPILE_OPTIONS -O3)
