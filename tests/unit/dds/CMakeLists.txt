roachlab_add_gtest(cdr_roundtrip_test SOURCES cdr_roundtrip_test.cpp LIBS roachlab_dds LABELS unit)
# Creates (loopback-only) participants, so it is in the integration tier.
roachlab_add_gtest(qos_profiles_test SOURCES qos_profiles_test.cpp LIBS roachlab_dds
  LABELS integration)
target_compile_definitions(qos_profiles_test PRIVATE ROACHLAB_QOS_FILE_PATH="${ROACHLAB_QOS_FILE}")

roachlab_add_gtest(wire_golden_test SOURCES wire_golden_test.cpp LIBS roachlab_test_samples
  LABELS unit)
target_compile_definitions(wire_golden_test PRIVATE
  ROACHLAB_WIRE_GOLDEN_PATH="${CMAKE_CURRENT_SOURCE_DIR}/wire_golden.txt")

roachlab_add_gtest(security_docs_test SOURCES security_docs_test.cpp LIBS roachlab_dds
  LABELS unit)

roachlab_add_gtest(host_time_fields_test SOURCES host_time_fields_test.cpp
  LIBS roachlab_dds roachlab_idl_text LABELS unit)
