roachlab_add_gtest(cdr_roundtrip_test SOURCES cdr_roundtrip_test.cpp LIBS roachlab_dds LABELS unit)
# Creates (loopback-only) participants, so it is in the integration tier.
roachlab_add_gtest(qos_profiles_test SOURCES qos_profiles_test.cpp LIBS roachlab_dds
  LABELS integration)
target_compile_definitions(qos_profiles_test PRIVATE ROACHLAB_QOS_FILE_PATH="${ROACHLAB_QOS_FILE}")
