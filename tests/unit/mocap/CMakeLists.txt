roachlab_add_gtest(frame_converter_test SOURCES frame_converter_test.cpp LIBS roachlab_mocap
  LABELS unit)
