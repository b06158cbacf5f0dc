add_library(wingrock_studies study.cpp run.cpp plots.cpp fit_verb.cpp compare_verb.cpp tune_verb.cpp)
add_library(wingrock::studies ALIAS wingrock_studies)
target_link_libraries(wingrock_studies PUBLIC wingrock::optim tomlplusplus::tomlplusplus
  PRIVATE nlohmann_json::nlohmann_json OpenMP::OpenMP_CXX wingrock_settings)

add_executable(wingrock main.cpp)
target_compile_definitions(wingrock PRIVATE WINGROCK_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
target_link_libraries(wingrock PRIVATE wingrock::studies CLI11::CLI11 wingrock_settings)
