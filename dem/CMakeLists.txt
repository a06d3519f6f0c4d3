# qsphere::dem — rigid multi-sphere normal impacts on a wall (the paper's section 4).
# Depends on Eigen, TBB, GSL, toml++ and nlohmann-json only: never on Embree or CGAL, nor on the geometry
# library (it shares two header-only files with it: geometry/error.hpp, geometry/counter_rng.hpp).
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
  PUBLIC Eigen3::Eigen TBB::tbb nlohmann_json::nlohmann_json
  PRIVATE GSL::gsl tomlplusplus::tomlplusplus)
