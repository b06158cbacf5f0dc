cmake_minimum_required(VERSION 3.25)
project(wingrock VERSION 0.1.0 LANGUAGES CXX)

set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)

option(WINGROCK_WERROR "Treat compiler warnings as errors" ON)
option(WINGROCK_SANITIZE "Build with AddressSanitizer and UBSan" OFF)

# Every dependency comes from Debian packages; nothing is downloaded.
find_package(Eigen3 3.4 REQUIRED NO_MODULE)
find_package(OpenMP REQUIRED COMPONENTS CXX)
find_package(Threads REQUIRED)
find_package(NLopt REQUIRED)
find_package(Ceres REQUIRED)
find_package(SUNDIALS REQUIRED COMPONENTS cvode kinsol nvecserial)
find_package(tomlplusplus REQUIRED)
find_package(CLI11 REQUIRED)
find_package(nlohmann_json 3 REQUIRED)
find_package(GTest REQUIRED)
find_package(benchmark REQUIRED)

# Project-wide compile settings, applied to each target through this interface.
add_library(wingrock_settings INTERFACE)
target_compile_options(wingrock_settings INTERFACE -Wall -Wextra -Wpedantic -Wshadow
  -Wnon-virtual-dtor -Wconversion -Wno-sign-conversion)
# GCC 12 reports false -Wrestrict errors inside libstdc++ for `"a" + std::string`
# (GCC bug 105329); the warning stays on for other compilers.
if(CMAKE_CXX_COMPILER_ID STREQUAL "GNU" AND CMAKE_CXX_COMPILER_VERSION VERSION_LESS 13)
  target_compile_options(wingrock_settings INTERFACE -Wno-restrict)
endif()
if(WINGROCK_WERROR)
  target_compile_options(wingrock_settings INTERFACE -Werror)
endif()
if(WINGROCK_SANITIZE)
  target_compile_options(wingrock_settings INTERFACE -fsanitize=address,undefined -fno-omit-frame-pointer
    -fno-sanitize-recover=undefined)
  target_link_options(wingrock_settings INTERFACE -fsanitize=address,undefined)
endif()

add_subdirectory(core)
add_subdirectory(fitting)
add_subdirectory(optim)
add_subdirectory(studies)

include(CTest)
if(BUILD_TESTING)
  add_subdirectory(tests)
endif()
