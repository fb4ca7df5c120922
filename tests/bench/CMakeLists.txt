# Benchmarks (Google Benchmark). Not run by ctest; docs/ quotes their figures with the command.
find_package(benchmark REQUIRED)
add_subdirectory(protocol)
add_subdirectory(sim)
add_subdirectory(vision)
add_subdirectory(learning)
add_subdirectory(data)
add_subdirectory(planning)
add_subdirectory(dds)
