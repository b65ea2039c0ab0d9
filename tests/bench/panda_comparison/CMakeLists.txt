# Benchmark of the comparison fabric (robots/panda comparison_fabric.hpp), the
# fabric of a published generated-C export built from loom's parts. Run with
# scripts/bench comparison (which builds it at -O2, the level of the published count).
add_executable(loom_bench_comparison_fabric comparison_fabric_bench.cpp)
target_link_libraries(loom_bench_comparison_fabric PRIVATE loom::panda benchmark::benchmark)
target_include_directories(loom_bench_comparison_fabric PRIVATE ${PROJECT_SOURCE_DIR}/tests/robots/panda)
