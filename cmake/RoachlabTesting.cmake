# Test helpers. Tiers are ctest labels:
#   unit         pure library tests, no DDS, no processes          (ctest -L unit)
#   integration  in-process / multi-process DDS on this host       (ctest -L integration)
#   system       real service binaries against the simulator       (ctest -L system)
#   interop      other DDS vendors reading our topics              (ctest -L interop)
#   fuzz-smoke   short libFuzzer runs                               (ctest -L fuzz-smoke)
#   calibration  the twin's scored cells against the real robot       (ctest -L calibration)
#   long         60 s MPC soak, 20 planner failovers, 10 failsafe kills (ctest -L long)
#   multihost    three hosts as network namespaces                    (ctest -L multihost)
#   parity       lockstep vs DDS, ~8 min                              (ctest -L parity)
# deploy/run-tests.sh (CI) runs every label but parity, in stages; docs in README.md "Tests".

find_package(GTest REQUIRED)
include(GoogleTest)

# roachlab_add_gtest(<name> SOURCES ... [LIBS ...] [LABELS ...] [TIMEOUT s])
function(roachlab_add_gtest name)
  cmake_parse_arguments(ARG "" "TIMEOUT" "SOURCES;LIBS;LABELS" ${ARGN})
  if(NOT ARG_LABELS)
    set(ARG_LABELS unit)
  endif()
  if(NOT ARG_TIMEOUT)
    set(ARG_TIMEOUT 120)
  endif()
  add_executable(${name} ${ARG_SOURCES})
  target_link_libraries(${name} PRIVATE ${ARG_LIBS} roachlab_test_support GTest::gtest
                                        GTest::gtest_main roachlab_warnings)
  gtest_discover_tests(${name}
    PROPERTIES LABELS "${ARG_LABELS}" TIMEOUT ${ARG_TIMEOUT}
    DISCOVERY_TIMEOUT 60)
endfunction()
