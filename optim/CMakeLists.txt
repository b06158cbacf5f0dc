add_library(wingrock_optim nlopt_info.cpp)
add_library(wingrock::optim ALIAS wingrock_optim)
target_link_libraries(wingrock_optim PUBLIC wingrock::fitting PRIVATE NLopt::nlopt wingrock_settings)
