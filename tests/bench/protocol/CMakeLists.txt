# Benchmarks for roachlab_protocol (Google Benchmark, not run by ctest).
add_executable(protocol_bench protocol_bench.cpp)
target_link_libraries(protocol_bench PRIVATE roachlab_protocol roachlab_test_support
                                             benchmark::benchmark roachlab_warnings)
