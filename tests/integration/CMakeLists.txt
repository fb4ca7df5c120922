# Integration tier: real DDS between threads or processes of this host (loopback / SHM only).
add_executable(dds_probe dds_probe.cpp)
target_link_libraries(dds_probe PRIVATE roachlab_runtime roachlab_test_support roachlab_warnings)

roachlab_add_gtest(two_process_test SOURCES two_process_test.cpp
  LIBS roachlab_dds LABELS integration TIMEOUT 120)
target_compile_definitions(two_process_test PRIVATE
  DDS_PROBE_PATH="$<TARGET_FILE:dds_probe>" ROACHLAB_QOS_FILE_PATH="${ROACHLAB_QOS_FILE}")
add_dependencies(two_process_test dds_probe)

roachlab_add_gtest(service_app_test SOURCES service_app_test.cpp LABELS integration TIMEOUT 120)
target_compile_definitions(service_app_test PRIVATE DDS_PROBE_PATH="$<TARGET_FILE:dds_probe>")
add_dependencies(service_app_test dds_probe)

add_test(NAME docs.topics_table_matches_code
  COMMAND "${CMAKE_CURRENT_SOURCE_DIR}/docs_topics_check.sh" $<TARGET_FILE:roachlab>
          "${PROJECT_SOURCE_DIR}/docs/topics.md" "${ROACHLAB_QOS_FILE}")
set_tests_properties(docs.topics_table_matches_code PROPERTIES LABELS "integration" TIMEOUT 60)

roachlab_add_gtest(status_reporter_test SOURCES status_reporter_test.cpp LIBS roachlab_dds
  LABELS integration TIMEOUT 60)
target_compile_definitions(status_reporter_test PRIVATE ROACHLAB_QOS_FILE_PATH="${ROACHLAB_QOS_FILE}")

roachlab_add_gtest(twin_radio_test SOURCES twin_radio_test.cpp LIBS roachlab_twin roachlab_radio
  LABELS integration TIMEOUT 120)

roachlab_add_gtest(deadline_counter_test SOURCES deadline_counter_test.cpp LIBS roachlab_dds
  LABELS integration TIMEOUT 60)
target_compile_definitions(deadline_counter_test PRIVATE ROACHLAB_QOS_FILE_PATH="${ROACHLAB_QOS_FILE}")

# The real-time services (radio gateway, mocap, planner) load at most 40 shared libraries.
add_test(NAME build.realtime_services_load_few_libraries
  COMMAND "${CMAKE_CURRENT_SOURCE_DIR}/link_count_check.sh" 40 $<TARGET_FILE:radio_gateway>
          $<TARGET_FILE:mocap> $<TARGET_FILE:planner>)
set_tests_properties(build.realtime_services_load_few_libraries PROPERTIES LABELS "integration"
  TIMEOUT 30)

# DDS Security with a lab made by deploy/security (openssl); domain 99.
roachlab_add_gtest(security_test SOURCES security_test.cpp LIBS roachlab_dds
  LABELS integration TIMEOUT 120)
target_compile_definitions(security_test PRIVATE ROACHLAB_QOS_FILE_PATH="${ROACHLAB_QOS_FILE}"
  ROACHLAB_SECURITY_TOOL="${PROJECT_SOURCE_DIR}/deploy/security"
  ROACHLAB_CLI_PATH="$<TARGET_FILE:roachlab>")
add_dependencies(security_test roachlab)

roachlab_add_gtest(serialized_endpoints_test SOURCES serialized_endpoints_test.cpp
  LIBS roachlab_dds LABELS integration TIMEOUT 60)
target_compile_definitions(serialized_endpoints_test PRIVATE
  ROACHLAB_QOS_FILE_PATH="${ROACHLAB_QOS_FILE}")
