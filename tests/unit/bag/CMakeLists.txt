roachlab_add_gtest(mcap_test SOURCES mcap_test.cpp LIBS roachlab_bag LABELS unit)
