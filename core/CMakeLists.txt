# core/: the mathematics of geometric fabrics. Eigen (fixed size) and <cmath> only.
file(GLOB LOOM_CORE_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/src/*.cpp)
# The instantiate_*.cpp files exist for the host's `nm` audit of core
# (tests/core): they give the library the object code of the maths. A
# bare-metal build has no such audit (its proof of no heap is the poison
# allocator the images link against, tests/target), and its images instantiate
# what they use from the headers, so there they would only cost compile time:
# the three are the heaviest translation units of the project (instantiate_specs
# alone about 40 s of CPU at -O3 on the host, several times that with
# arm-none-eabi-g++ on the 2-core VM), compiled twice, for cortex-m7 and cortex-m4f.
if(LOOM_BARE_METAL)
  list(FILTER LOOM_CORE_SOURCES EXCLUDE REGEX "/instantiate_[a-z_]+\\.cpp$")
endif()
loom_firmware_library(loom_core core SOURCES ${LOOM_CORE_SOURCES} DEPS Eigen3::Eigen)
