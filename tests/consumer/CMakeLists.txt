# A project outside the workbench that uses its installed core library.
cmake_minimum_required(VERSION 3.25)
project(wingrock_consumer LANGUAGES CXX)
set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
find_package(wingrock 0.1 REQUIRED)
add_executable(consumer main.cpp)
target_link_libraries(consumer PRIVATE wingrock::core)
