roachlab_add_gtest(monitor_unit_test SOURCES stats_test.cpp qos_compat_test.cpp json_test.cpp
  health_test.cpp LIBS roachlab_monitor roachlab_data roachlab_core LABELS unit)
# json_test parses the encoders' output with the project's JSON reader (core/json_value.hpp).
