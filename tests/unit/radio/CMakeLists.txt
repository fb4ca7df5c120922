roachlab_add_gtest(command_gate_test SOURCES command_gate_test.cpp LIBS roachlab_radio LABELS unit)
roachlab_add_gtest(telemetry_converter_test SOURCES telemetry_converter_test.cpp
  LIBS roachlab_radio LABELS unit)
roachlab_add_gtest(robot_link_test SOURCES robot_link_test.cpp LIBS roachlab_radio LABELS unit)
