# Cortex-M7 bare metal (QEMU mps2-an500), Debian's gcc-arm-none-eabi with newlib.
# The flags below are the ones that run on QEMU mps2-an500 (a Cortex-M7 with fpv5-d16).
#
# LOOM_SINGLE_PRECISION_FPU=ON builds for a float-only FPU instead (Cortex-M4F
# class: -mcpu=cortex-m4 -mfpu=fpv4-sp-d16). The M4 instruction set and FPv4-SP
# are subsets of the M7's, so the same QEMU mps2-an500 model runs those images.
#
# Tests and images run through toolchains/cortex-m7/run-qemu (a timeout around
# qemu-system-arm that returns the semihosting exit code).
set(CMAKE_SYSTEM_NAME Generic)
set(CMAKE_SYSTEM_PROCESSOR arm)

set(CMAKE_C_COMPILER arm-none-eabi-gcc)
set(CMAKE_CXX_COMPILER arm-none-eabi-g++)
set(CMAKE_ASM_COMPILER arm-none-eabi-gcc)
set(CMAKE_AR arm-none-eabi-ar CACHE FILEPATH "")
set(CMAKE_RANLIB arm-none-eabi-ranlib CACHE FILEPATH "")
set(CMAKE_SIZE arm-none-eabi-size CACHE FILEPATH "")
set(CMAKE_OBJDUMP arm-none-eabi-objdump CACHE FILEPATH "")
set(CMAKE_NM arm-none-eabi-nm CACHE FILEPATH "")

# The compiler checks cannot link a program without our startup and linker script.
set(CMAKE_TRY_COMPILE_TARGET_TYPE STATIC_LIBRARY)
list(APPEND CMAKE_TRY_COMPILE_PLATFORM_VARIABLES LOOM_SINGLE_PRECISION_FPU)

if(LOOM_SINGLE_PRECISION_FPU)
  set(LOOM_CPU_FLAGS "-mcpu=cortex-m4 -mthumb -mfpu=fpv4-sp-d16 -mfloat-abi=hard")
else()
  set(LOOM_CPU_FLAGS "-mcpu=cortex-m7 -mthumb -mfpu=fpv5-d16 -mfloat-abi=hard")
endif()

# -fstack-usage / -fcallgraph-info=su: per-function frames and the call graph
# (<object>.su, <object>.ci) for the worst-case stack of scripts/measure-target.
set(LOOM_ANALYSIS_FLAGS "-fstack-usage -fcallgraph-info=su")
set(CMAKE_C_FLAGS_INIT "${LOOM_CPU_FLAGS} -ffunction-sections -fdata-sections ${LOOM_ANALYSIS_FLAGS}")
set(CMAKE_CXX_FLAGS_INIT
    "${LOOM_CPU_FLAGS} -ffunction-sections -fdata-sections -fno-exceptions -fno-rtti -fno-threadsafe-statics ${LOOM_ANALYSIS_FLAGS}")
set(CMAKE_ASM_FLAGS_INIT "${LOOM_CPU_FLAGS}")
# The startup code (toolchains/cortex-m7) replaces crt0; the linker script is
# added per executable by loom_target_runtime so that the path stays absolute.
set(CMAKE_EXE_LINKER_FLAGS_INIT "--specs=nano.specs -nostartfiles -Wl,--gc-sections")

set(CMAKE_CROSSCOMPILING_EMULATOR ${CMAKE_CURRENT_LIST_DIR}/cortex-m7/run-qemu)

# Nothing from the host is searched, except Eigen (header-only, target neutral).
set(CMAKE_FIND_ROOT_PATH /usr/lib/arm-none-eabi)
set(CMAKE_FIND_ROOT_PATH_MODE_PROGRAM NEVER)
set(CMAKE_FIND_ROOT_PATH_MODE_LIBRARY ONLY)
set(CMAKE_FIND_ROOT_PATH_MODE_INCLUDE ONLY)
set(CMAKE_FIND_ROOT_PATH_MODE_PACKAGE ONLY)
set(Eigen3_DIR /usr/share/eigen3/cmake CACHE PATH "Eigen3 CMake config (header-only, shared with the host)")

set(LOOM_TARGET_BOARD mps2-an500 CACHE STRING "QEMU machine the bare-metal images run on")

# No host library exists for the target: pkg-config must find none.
set(ENV{PKG_CONFIG_LIBDIR} "/nonexistent-no-host-packages-for-bare-metal")
set(ENV{PKG_CONFIG_PATH} "")
