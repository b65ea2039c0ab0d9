# aarch64 Linux (the PREEMPT_RT controller build), Debian's g++-aarch64-linux-gnu.
# Tests run under qemu-aarch64 through CMAKE_CROSSCOMPILING_EMULATOR, so plain
# `ctest` works unchanged (binfmt is not set up on the CI machines: Debian 12
# with qemu-user registers no binfmt handler, so the emulator must be named).
set(CMAKE_SYSTEM_NAME Linux)
set(CMAKE_SYSTEM_PROCESSOR aarch64)

set(CMAKE_C_COMPILER aarch64-linux-gnu-gcc)
set(CMAKE_CXX_COMPILER aarch64-linux-gnu-g++)

set(LOOM_AARCH64_SYSROOT /usr/aarch64-linux-gnu)
set(CMAKE_CROSSCOMPILING_EMULATOR "qemu-aarch64;-L;${LOOM_AARCH64_SYSROOT}")

# Libraries and packages come from the aarch64 side only, so a host (x86-64)
# library such as MuJoCo or Google Benchmark is never picked up: host-only
# parts then see their find_package() fail and leave themselves out.
set(CMAKE_FIND_ROOT_PATH ${LOOM_AARCH64_SYSROOT} /usr/lib/aarch64-linux-gnu)
set(CMAKE_FIND_ROOT_PATH_MODE_PROGRAM NEVER)
set(CMAKE_FIND_ROOT_PATH_MODE_LIBRARY ONLY)
set(CMAKE_FIND_ROOT_PATH_MODE_INCLUDE ONLY)
set(CMAKE_FIND_ROOT_PATH_MODE_PACKAGE ONLY)
set(CMAKE_LIBRARY_ARCHITECTURE aarch64-linux-gnu)

# Eigen is header-only and architecture independent: use the host's copy
# (its include dir is /usr/include/eigen3, which holds Eigen alone).
set(Eigen3_DIR /usr/share/eigen3/cmake CACHE PATH "Eigen3 CMake config (header-only, shared with the host)")

# pkg-config (e.g. orocos-kdl) must only see aarch64 .pc files.
set(ENV{PKG_CONFIG_LIBDIR} "/usr/lib/aarch64-linux-gnu/pkgconfig")
set(ENV{PKG_CONFIG_PATH} "")
