# Unit tests for roachlab_sim.
roachlab_add_gtest(sim_firmware_test SOURCES firmware_test.cpp LIBS roachlab_sim LABELS unit)
roachlab_add_gtest(sim_simulator_test SOURCES simulator_test.cpp LIBS roachlab_sim LABELS unit
                   TIMEOUT 300)
