# System tier: real service binaries against the simulator twin.
roachlab_add_gtest(gateway_failsafe_test SOURCES gateway_failsafe_test.cpp
  LIBS roachlab_twin roachlab_dds LABELS system TIMEOUT 120)
target_compile_definitions(gateway_failsafe_test PRIVATE
  RADIO_GATEWAY_PATH="$<TARGET_FILE:radio_gateway>" ROACHLAB_PATH="$<TARGET_FILE:roachlab>"
  ROACHLAB_QOS_FILE_PATH="${ROACHLAB_QOS_FILE}")
add_dependencies(gateway_failsafe_test radio_gateway roachlab)

roachlab_add_gtest(mocap_test SOURCES mocap_test.cpp LIBS roachlab_twin roachlab_dds
  LABELS system TIMEOUT 120)
target_compile_definitions(mocap_test PRIVATE MOCAP_PATH="$<TARGET_FILE:mocap>"
  ROACHLAB_QOS_FILE_PATH="${ROACHLAB_QOS_FILE}")
add_dependencies(mocap_test mocap)

roachlab_add_gtest(sim_stack_test SOURCES sim_stack_test.cpp LIBS roachlab_dds
  LABELS system TIMEOUT 120)
target_compile_definitions(sim_stack_test PRIVATE SIM_PATH="$<TARGET_FILE:sim>"
  RADIO_GATEWAY_PATH="$<TARGET_FILE:radio_gateway>" MOCAP_PATH="$<TARGET_FILE:mocap>"
  ROACHLAB_PATH="$<TARGET_FILE:roachlab>" ROACHLAB_QOS_FILE_PATH="${ROACHLAB_QOS_FILE}")
add_dependencies(sim_stack_test sim radio_gateway mocap roachlab)

roachlab_add_gtest(vision_features_test SOURCES vision_features_test.cpp LIBS roachlab_dds
  LABELS system TIMEOUT 120)
target_compile_definitions(vision_features_test PRIVATE SIM_PATH="$<TARGET_FILE:sim>"
  VISION_FEATURES_PATH="$<TARGET_FILE:vision_features>"
  ROACHLAB_QOS_FILE_PATH="${ROACHLAB_QOS_FILE}")
add_dependencies(vision_features_test sim vision_features)
