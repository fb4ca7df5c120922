# The flag checks shared by every executable.
roachlab_add_gtest(cli_checks_test SOURCES cli_checks_test.cpp LIBS roachlab_cli_checks
  LABELS unit)

roachlab_add_gtest(progress_test SOURCES progress_test.cpp LIBS roachlab_runtime LABELS unit)
