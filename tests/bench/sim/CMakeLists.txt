# Benchmarks and tools for roachlab_sim.
add_executable(sim_bench sim_bench.cpp)
target_link_libraries(sim_bench PRIVATE roachlab_sim benchmark::benchmark roachlab_warnings)

# Prints the simulated calibration figures beside the real ones (docs/simulator.md). The new
# cells read the real lab logs (roachlab_data's importer) from ../shared by default.
add_executable(sim_calibrate sim_calibrate.cpp)
target_link_libraries(sim_calibrate PRIVATE roachlab_sim roachlab_data roachlab_warnings
                                            roachlab_learning_avx512_gcc12_workaround)
target_compile_definitions(sim_calibrate PRIVATE
                           ROACHLAB_SHARED_DIR_DEFAULT="${ROACHLAB_SHARED_DIR}")
