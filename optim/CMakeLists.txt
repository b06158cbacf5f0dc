add_library(wingrock_optim nlopt_info.cpp flap_space.cpp objective.cpp journal.cpp tuner.cpp)
add_library(wingrock::optim ALIAS wingrock_optim)
target_link_libraries(wingrock_optim PUBLIC wingrock::fitting PRIVATE NLopt::nlopt nlohmann_json::nlohmann_json
  Threads::Threads wingrock_settings)
