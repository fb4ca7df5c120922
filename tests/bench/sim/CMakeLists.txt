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

# Calibration smoke (label calibration, in the default test run): every scored cell of the twin
# against the real robot, 200 rollouts per terrain (the straight-command drift, cell d, has a
# standard error of about 0.1 rad/s at 60), seed 1, within 1.5x of the real value, except the new
# cells listed as known gaps in sim_calibrate.cpp. A physics change that breaks the twin fails
# here. About 2 min of CPU.
add_test(NAME calibration.twin_cells_within_tolerance
  COMMAND sim_calibrate --rollouts 200 --seed 1 --check
          --lab "${ROACHLAB_SHARED_DIR}/data/velociroach-lab")
set_tests_properties(calibration.twin_cells_within_tolerance PROPERTIES LABELS "calibration"
  TIMEOUT 300 PASS_REGULAR_EXPRESSION "CHECK PASSED")
