roachlab_add_gtest(frame_converter_test SOURCES frame_converter_test.cpp LIBS roachlab_mocap
  LABELS unit)
roachlab_add_gtest(mocap_source_filter_test SOURCES source_filter_test.cpp LIBS roachlab_mocap
  LABELS unit)
