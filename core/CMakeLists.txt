# core/: the mathematics of geometric fabrics. Eigen (fixed size) and <cmath> only.
# Most of it is templates in the headers; the heap audit (tests/audit) instantiates
# them for the dimensions loom's robots use.
file(GLOB LOOM_CORE_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/src/*.cpp)
loom_firmware_library(loom_core core SOURCES ${LOOM_CORE_SOURCES} DEPS Eigen3::Eigen)
