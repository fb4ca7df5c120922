# Unit tests of roachlab_experiments: cell lists, settings checks, paper numbers, charts, and a
# tiny suite (Table II, 2 runs) run with 1 and 2 worker threads (identical results), ~20 s.
find_package(OpenCV REQUIRED COMPONENTS core imgcodecs)
roachlab_add_gtest(experiments_test SOURCES experiments_test.cpp
                   LIBS roachlab_experiments ${OpenCV_LIBS} LABELS unit TIMEOUT 120)
target_include_directories(experiments_test SYSTEM PRIVATE ${OpenCV_INCLUDE_DIRS})

# The whole suite in its smoke configuration through the roachlab command (~40-80 s).
add_test(NAME experiments.smoke_suite
  COMMAND "${CMAKE_CURRENT_SOURCE_DIR}/smoke_test.sh" $<TARGET_FILE:roachlab>)
set_tests_properties(experiments.smoke_suite PROPERTIES LABELS "experiments" TIMEOUT 300)
