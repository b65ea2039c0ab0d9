# A bare-metal firmware image for the Cortex-M7 (QEMU mps2-an500) from loom's
# installed bare-metal package (cmake --install of its cortex-m7 build):
#   cmake -S examples/bare_metal_cycle -B build-image -G Ninja \
#     -DCMAKE_TOOLCHAIN_FILE=<loom>/toolchains/arm-none-eabi-cortex-m7.cmake \
#     -Dloom_DIR=<prefix>/lib/cmake/loom
#   cmake --build build-image && <prefix>/lib/loom/mps2-an500/run-qemu build-image/bare_metal_cycle.elf
# (loom_DIR rather than CMAKE_PREFIX_PATH: the toolchain file confines package
# searches to the target's sysroot.) For the float-only FPU build of loom
# (preset cortex-m4f) add -DLOOM_SINGLE_PRECISION_FPU=ON: the package's
# loom::Scalar is then float.
cmake_minimum_required(VERSION 3.25)
project(loom_example_bare_metal_cycle LANGUAGES CXX)
set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
find_package(loom REQUIRED)
add_executable(bare_metal_cycle main.cpp)
set_target_properties(bare_metal_cycle PROPERTIES SUFFIX .elf)
target_link_libraries(bare_metal_cycle PRIVATE
  loom::point2d loom::core     # the fabric
  loom::firmware_flags         # compiled as loom's firmware is: no exceptions, no RTTI, -Wconversion
  loom::mps2_an500             # startup, linker script, semihosting (QEMU's board)
  loom::no_heap)               # any heap use fails the link
