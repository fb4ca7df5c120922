roachlab_add_gtest(io_test SOURCES io_test.cpp LIBS roachlab_io LABELS unit)
