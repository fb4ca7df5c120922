roachlab_add_gtest(state_test SOURCES state_test.cpp LIBS roachlab_state LABELS unit)
