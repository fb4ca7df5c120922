roachlab_add_gtest(terrain_camera_test SOURCES terrain_camera_test.cpp
  LIBS roachlab_twin roachlab_vision LABELS unit)
