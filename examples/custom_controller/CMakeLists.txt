# A controller of one's own from loom's parts (the CiA 402 drive group, a bus
# set, the virtual bus, a fabric from robots/point2d), against the installed package:
#   cmake -S examples/custom_controller -B build-example -DCMAKE_PREFIX_PATH=<loom's install prefix>
cmake_minimum_required(VERSION 3.25)
project(loom_example_custom_controller LANGUAGES CXX)
set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
find_package(loom REQUIRED)
add_executable(custom_controller main.cpp)
# The controller is firmware (stage_controller.hpp): compiled as loom's own is.
target_link_libraries(custom_controller PRIVATE loom::cia402 loom::canopen loom::can loom::supervisor loom::point2d loom::core
                      loom::firmware_flags)
