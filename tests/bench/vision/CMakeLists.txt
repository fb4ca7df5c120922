# Benchmarks for roachlab_vision (docs/vision.md quotes the figures with the command).
add_executable(vision_bench vision_bench.cpp)
target_link_libraries(vision_bench PRIVATE roachlab_vision benchmark::benchmark roachlab_warnings)
target_compile_definitions(vision_bench PRIVATE ROACHLAB_SHARED_DIR="${ROACHLAB_SHARED_DIR}")
