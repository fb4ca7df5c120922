# Unit tests of roachlab_planning (ctest -L unit; each well under 30 s).
set(planning_test_libs roachlab_planning roachlab_learning_avx512_gcc12_workaround)
roachlab_add_gtest(planning_paths_test SOURCES paths_test.cpp LIBS ${planning_test_libs}
                   LABELS unit)
roachlab_add_gtest(planning_cost_test SOURCES cost_test.cpp LIBS ${planning_test_libs}
                   LABELS unit)
roachlab_add_gtest(planning_mpc_test SOURCES mpc_test.cpp LIBS ${planning_test_libs}
                   LABELS unit)
roachlab_add_gtest(planning_correction_test SOURCES correction_test.cpp LIBS ${planning_test_libs}
                   LABELS unit)
roachlab_add_gtest(planning_samplers_test SOURCES samplers_test.cpp LIBS ${planning_test_libs}
                   LABELS unit)
roachlab_add_gtest(planning_baselines_test SOURCES baselines_test.cpp LIBS ${planning_test_libs}
                   LABELS unit)
# Runs the simulator: the differential drive and a quickly trained MPC on the straight path
# (about 5 s in all).
roachlab_add_gtest(planning_runner_test SOURCES runner_test.cpp LIBS ${planning_test_libs}
                   LABELS unit TIMEOUT 60)
# The closed-loop step (stop reasons, gating, executed trajectory) and the runner driving it; the
# topic conversion shared by the planner and the recorder, fed hand-built and simulator-recorded
# topic sequences (a few seconds: two short simulator runs each).
roachlab_add_gtest(planning_closed_loop_test SOURCES closed_loop_test.cpp LIBS ${planning_test_libs}
                   LABELS unit TIMEOUT 60)
roachlab_add_gtest(planning_topic_inputs_test SOURCES topic_inputs_test.cpp
                   LIBS ${planning_test_libs} roachlab_topic_inputs roachlab_radio
                   LABELS unit TIMEOUT 60)
roachlab_add_gtest(planning_ensemble_test SOURCES ensemble_test.cpp LIBS ${planning_test_libs}
                   LABELS unit)
