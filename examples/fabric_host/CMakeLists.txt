# A host program that uses loom's fabric maths from the installed package:
#   cmake -S examples/fabric_host -B build-example -DCMAKE_PREFIX_PATH=<loom's install prefix>
cmake_minimum_required(VERSION 3.25)
project(loom_example_fabric_host LANGUAGES CXX)
set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
find_package(loom REQUIRED)
add_executable(fabric_host main.cpp)
# loom::core alone: a host program keeps its own flags (exceptions, RTTI); the
# firmware flags are loom's own (a firmware target opts in with loom::firmware_flags).
target_link_libraries(fabric_host PRIVATE loom::core)
