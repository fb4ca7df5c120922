roachlab_add_gtest(liveview_test SOURCES liveview_test.cpp LIBS roachlab_liveview LABELS unit)
