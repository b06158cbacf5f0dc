cmake_minimum_required(VERSION 3.25)
project(wingrock VERSION 0.1.0 LANGUAGES CXX)

set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)

include(CTest)  # BUILD_TESTING, ON by default
option(WINGROCK_WERROR "Treat compiler warnings as errors" ON)
option(WINGROCK_SANITIZE "Build with AddressSanitizer and UBSan" OFF)
option(WINGROCK_BENCHMARK "Build `wingrock bench` on Google Benchmark" ${BUILD_TESTING})
option(WINGROCK_MPI "Run sweeps and tuning studies on MPI ranks (Open MPI, MPI::MPI_CXX)" OFF)
option(WINGROCK_NATIVE "Compile for this machine's instruction set (-march=native): faster, not portable" OFF)
option(WINGROCK_PYTHON "Build the Python module (import wingrock; pybind11, NumPy)" ON)
# The libraries link into the Python module (a shared object) as well as the command.
set(CMAKE_POSITION_INDEPENDENT_CODE ON)

# Every dependency comes from Debian packages; nothing is downloaded.
find_package(Eigen3 3.4 REQUIRED NO_MODULE)
find_package(OpenMP REQUIRED COMPONENTS CXX)
include(cmake/openmp_c_shim.cmake)  # before SUNDIALS: its OpenMP vector names OpenMP::OpenMP_C
find_package(spectra 1.0 REQUIRED)
find_package(Threads REQUIRED)
find_package(NLopt REQUIRED)
find_package(Ceres REQUIRED)
find_package(SUNDIALS REQUIRED COMPONENTS cvode kinsol nvecserial)
find_package(tomlplusplus REQUIRED)
find_package(CLI11 REQUIRED)
find_package(nlohmann_json 3 REQUIRED)
if(WINGROCK_MPI)
  find_package(MPI REQUIRED COMPONENTS CXX)
endif()
if(BUILD_TESTING)
  find_package(GTest REQUIRED)
endif()
if(WINGROCK_PYTHON)
  # Debian's interpreter, whose packages hold pybind11 and NumPy (not another python3 on PATH).
  if(NOT DEFINED Python3_EXECUTABLE AND EXISTS /usr/bin/python3)
    set(Python3_EXECUTABLE /usr/bin/python3)
  endif()
  find_package(Python3 COMPONENTS Interpreter Development.Module NumPy)
  find_package(pybind11 2.10 CONFIG)
  if(NOT Python3_FOUND OR NOT pybind11_FOUND)
    message(STATUS "wingrock: no Python module (install pybind11-dev, python3-dev and python3-numpy)")
    set(WINGROCK_PYTHON OFF)
  endif()
endif()
if(WINGROCK_BENCHMARK)
  find_package(benchmark REQUIRED)
endif()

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
# No code reads errno after a math call; without it sqrt vectorises.
target_compile_options(wingrock_settings INTERFACE -fno-math-errno)
if(WINGROCK_NATIVE)
  target_compile_options(wingrock_settings INTERFACE -march=native)
  # GCC 12 reports a false "may be used uninitialized" inside its own AVX-512
  # intrinsics as Eigen's matrix products inline them.
  if(CMAKE_CXX_COMPILER_ID STREQUAL "GNU")
    target_compile_options(wingrock_settings INTERFACE -Wno-maybe-uninitialized)
  endif()
endif()
if(WINGROCK_SANITIZE)
  target_compile_options(wingrock_settings INTERFACE -fsanitize=address,undefined -fno-omit-frame-pointer
    -fno-sanitize-recover=undefined)
  target_link_options(wingrock_settings INTERFACE -fsanitize=address,undefined)
endif()

# A library of the workbench: target wingrock_<name>, alias and export name wingrock::<name>.
function(wingrock_library name)
  add_library(wingrock_${name} ${ARGN})
  add_library(wingrock::${name} ALIAS wingrock_${name})
  set_target_properties(wingrock_${name} PROPERTIES EXPORT_NAME ${name})
  target_include_directories(wingrock_${name} PUBLIC $<BUILD_INTERFACE:${PROJECT_SOURCE_DIR}>
    $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}/wingrock>)
  target_link_libraries(wingrock_${name} PRIVATE $<BUILD_INTERFACE:wingrock_settings>)
endfunction()

include(GNUInstallDirs)
add_subdirectory(core)
add_subdirectory(fitting)
add_subdirectory(optim)
add_subdirectory(studies)
if(WINGROCK_PYTHON)
  add_subdirectory(python)
endif()

if(BUILD_TESTING)
  add_subdirectory(tests)
endif()

# Installation: headers, libraries and an exported package, so another CMake
# project can `find_package(wingrock)` and link wingrock::core (or fitting, optim).
include(CMakePackageConfigHelpers)
install(TARGETS wingrock_core wingrock_fitting wingrock_optim EXPORT wingrockTargets
  ARCHIVE DESTINATION ${CMAKE_INSTALL_LIBDIR} LIBRARY DESTINATION ${CMAKE_INSTALL_LIBDIR})
install(TARGETS wingrock RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
# The shipped studies, where the installed binary looks for them by name
# (<prefix>/bin/../share/wingrock/studies; studies/study_files.hpp).
install(DIRECTORY studies/ DESTINATION ${CMAKE_INSTALL_DATADIR}/wingrock/studies FILES_MATCHING PATTERN "*.toml")
foreach(dir core fitting optim)
  install(DIRECTORY ${dir}/ DESTINATION ${CMAKE_INSTALL_INCLUDEDIR}/wingrock/${dir}
    FILES_MATCHING PATTERN "*.hpp")
endforeach()
install(EXPORT wingrockTargets NAMESPACE wingrock:: DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/wingrock)
configure_package_config_file(cmake/wingrockConfig.cmake.in ${CMAKE_CURRENT_BINARY_DIR}/wingrockConfig.cmake
  INSTALL_DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/wingrock)
write_basic_package_version_file(${CMAKE_CURRENT_BINARY_DIR}/wingrockConfigVersion.cmake
  COMPATIBILITY SameMinorVersion)
install(FILES ${CMAKE_CURRENT_BINARY_DIR}/wingrockConfig.cmake ${CMAKE_CURRENT_BINARY_DIR}/wingrockConfigVersion.cmake
  cmake/openmp_c_shim.cmake DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/wingrock)
