# Unit tests for roachlab_sim.
roachlab_add_gtest(sim_firmware_test SOURCES firmware_test.cpp LIBS roachlab_sim LABELS unit)
roachlab_add_gtest(sim_simulator_test SOURCES simulator_test.cpp LIBS roachlab_sim LABELS unit
                   TIMEOUT 300)
find_package(mujoco REQUIRED)
roachlab_add_gtest(sim_hfield_contact_test SOURCES hfield_contact_test.cpp
                   LIBS roachlab_sim mujoco::mujoco LABELS unit)
target_include_directories(sim_hfield_contact_test PRIVATE ${PROJECT_SOURCE_DIR}/common/sim/src)
