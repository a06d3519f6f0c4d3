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
