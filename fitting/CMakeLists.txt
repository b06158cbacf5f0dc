wingrock_library(fitting roll_moment_model.cpp equation_error.cpp reduced_ode.cpp output_error.cpp lag_model.cpp
  model_file.cpp
  reduced_flap.cpp
  hopf.cpp
  closed_loop.cpp)
target_link_libraries(wingrock_fitting PUBLIC wingrock::core
  PRIVATE Ceres::ceres SUNDIALS::cvode SUNDIALS::kinsol SUNDIALS::nvecserial nlohmann_json::nlohmann_json)
