wingrock_library(core
  grid/grid.cpp
  grid/deformation.cpp
  grid/swept_volumes.cpp
  flow/solver.cpp
  flow/analysis.cpp
  dynamics/limit_cycle.cpp
  dynamics/flap_law.cpp
  coupling/march.cpp
  coupling/checkpoint.cpp
  coupling/simulation.cpp
  theory/theory.cpp
  io/output.cpp
  io/history.cpp)
target_link_libraries(wingrock_core PUBLIC Eigen3::Eigen OpenMP::OpenMP_CXX)
