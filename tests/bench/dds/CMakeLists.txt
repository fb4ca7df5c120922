# DDS Security's latency cost (not run by ctest; docs/security.md quotes it).
add_executable(security_latency_bench security_latency_bench.cpp)
target_link_libraries(security_latency_bench PRIVATE roachlab_dds roachlab_test_support
                                                     roachlab_warnings)
target_compile_definitions(security_latency_bench PRIVATE
  ROACHLAB_QOS_FILE_PATH="${ROACHLAB_QOS_FILE}"
  ROACHLAB_SECURITY_TOOL="${PROJECT_SOURCE_DIR}/deploy/security"
  ROACHLAB_CLI_PATH="$<TARGET_FILE:roachlab>")
add_dependencies(security_latency_bench roachlab)
