roachlab_add_gtest(monitor_unit_test SOURCES stats_test.cpp qos_compat_test.cpp json_test.cpp
  health_test.cpp LIBS roachlab_monitor roachlab_data LABELS unit)
# json_test parses the encoders' output with roachlab_data's RFC 8259 parser (internal header).
target_include_directories(monitor_unit_test PRIVATE ${PROJECT_SOURCE_DIR}/common/data/src)
