# Benchmarks and tools for roachlab_sim.
add_executable(sim_bench sim_bench.cpp)
target_link_libraries(sim_bench PRIVATE roachlab_sim benchmark::benchmark roachlab_warnings)

# Prints the simulated calibration figures beside the real ones (docs/simulator.md).
add_executable(sim_calibrate sim_calibrate.cpp)
target_link_libraries(sim_calibrate PRIVATE roachlab_sim roachlab_warnings)
