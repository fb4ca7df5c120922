# The flag checks shared by every executable.
roachlab_add_gtest(cli_checks_test SOURCES cli_checks_test.cpp LIBS roachlab_cli_checks
  LABELS unit)
