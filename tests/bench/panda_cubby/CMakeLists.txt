# Benchmark of one control cycle of the Panda cubby fabric. Run with scripts/bench (or scripts/report cubby-cycle).
add_executable(loom_bench_cubby_cycle cubby_cycle_bench.cpp)
target_link_libraries(loom_bench_cubby_cycle PRIVATE loom::panda benchmark::benchmark)
# The collision layer's cost against the number of spheres and walls (scripts/report collision-scaling).
add_executable(loom_bench_collision_scaling collision_scaling.cpp)
target_link_libraries(loom_bench_collision_scaling PRIVATE loom::panda)
