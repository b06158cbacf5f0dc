add_library(wingrock_core
  grid/grid.cpp
  grid/deformation.cpp
  flow/solver.cpp
  flow/analysis.cpp
  dynamics/limit_cycle.cpp
  dynamics/flap_law.cpp
  coupling/march.cpp
  coupling/checkpoint.cpp
  theory/theory.cpp
  io/output.cpp)
add_library(wingrock::core ALIAS wingrock_core)
target_include_directories(wingrock_core PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(wingrock_core PUBLIC Eigen3::Eigen OpenMP::OpenMP_CXX PRIVATE wingrock_settings)
