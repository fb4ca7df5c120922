# Benchmarks and experiments of roachlab_planning (not run by ctest; docs/planner.md quotes them).
#   planning_bench   Google Benchmark: one MPC planning step (image-conditioned model, folded /
#                    unfolded, N = 500 ... 10000) and the core's single-thread SGEMM peak
#   dd_tuning        differential-drive gain sweep on carpet in the lockstep simulator
add_executable(planning_bench planning_bench.cpp)
target_link_libraries(planning_bench PRIVATE roachlab_planning benchmark::benchmark
                                             roachlab_warnings
                                             roachlab_learning_avx512_gcc12_workaround)
target_compile_options(planning_bench PRIVATE $<$<NOT:$<CONFIG:Debug>>:-O3>)
target_compile_definitions(planning_bench PRIVATE EIGEN_DONT_PARALLELIZE)

add_executable(dd_tuning dd_tuning.cpp)
target_link_libraries(dd_tuning PRIVATE roachlab_planning roachlab_warnings)
