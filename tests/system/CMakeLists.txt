# System tier: real service binaries against the simulator twin.
add_library(roachlab_system_harness STATIC harness.cpp)
target_include_directories(roachlab_system_harness PUBLIC .)
target_compile_definitions(roachlab_system_harness PRIVATE
  ROACHLAB_QOS_FILE_PATH="${ROACHLAB_QOS_FILE}")
target_link_libraries(roachlab_system_harness PUBLIC roachlab_dds roachlab_test_support GTest::gtest
                                              PRIVATE roachlab_warnings)

# roachlab_system_test(<name> SOURCE <file> LIBS ... BINARIES <TARGET>=<MACRO> ...)
function(roachlab_system_test name)
  cmake_parse_arguments(ARG "" "SOURCE;LABEL;TIMEOUT" "LIBS;BINARIES" ${ARGN})
  if(NOT ARG_LABEL)
    set(ARG_LABEL system)
  endif()
  if(NOT ARG_TIMEOUT)
    set(ARG_TIMEOUT 120)
  endif()
  roachlab_add_gtest(${name} SOURCES ${ARG_SOURCE} LIBS roachlab_system_harness ${ARG_LIBS}
    LABELS ${ARG_LABEL} TIMEOUT ${ARG_TIMEOUT})
  foreach(pair IN LISTS ARG_BINARIES)
    string(REPLACE "=" ";" parts "${pair}")
    list(GET parts 0 target)
    list(GET parts 1 macro)
    target_compile_definitions(${name} PRIVATE ${macro}="$<TARGET_FILE:${target}>")
    add_dependencies(${name} ${target})
  endforeach()
endfunction()

roachlab_system_test(gateway_failsafe_test SOURCE gateway_failsafe_test.cpp LIBS roachlab_twin
  BINARIES radio_gateway=RADIO_GATEWAY_PATH roachlab=ROACHLAB_PATH)
roachlab_system_test(planner_standby_test SOURCE planner_standby_test.cpp LIBS roachlab_twin
  BINARIES radio_gateway=RADIO_GATEWAY_PATH mocap=MOCAP_PATH planner=PLANNER_PATH)
roachlab_system_test(mocap_test SOURCE mocap_test.cpp LIBS roachlab_twin
  BINARIES mocap=MOCAP_PATH)
roachlab_system_test(sim_stack_test SOURCE sim_stack_test.cpp
  BINARIES sim=SIM_PATH radio_gateway=RADIO_GATEWAY_PATH mocap=MOCAP_PATH roachlab=ROACHLAB_PATH)
roachlab_system_test(vision_features_test SOURCE vision_features_test.cpp
  BINARIES sim=SIM_PATH vision_features=VISION_FEATURES_PATH)
roachlab_system_test(gateway_corruption_test SOURCE gateway_corruption_test.cpp
  BINARIES sim=SIM_PATH radio_gateway=RADIO_GATEWAY_PATH roachlab=ROACHLAB_PATH)
roachlab_system_test(planner_loop_test SOURCE planner_loop_test.cpp
  BINARIES sim=SIM_PATH radio_gateway=RADIO_GATEWAY_PATH mocap=MOCAP_PATH planner=PLANNER_PATH)
roachlab_system_test(planner_mpc_test SOURCE planner_mpc_test.cpp
  BINARIES sim=SIM_PATH radio_gateway=RADIO_GATEWAY_PATH mocap=MOCAP_PATH planner=PLANNER_PATH
           roachlab=ROACHLAB_PATH)
roachlab_system_test(gateway_reconnect_test SOURCE gateway_reconnect_test.cpp LIBS roachlab_twin
  BINARIES radio_gateway=RADIO_GATEWAY_PATH)
roachlab_system_test(recorder_test SOURCE recorder_test.cpp LIBS roachlab_data
  BINARIES sim=SIM_PATH radio_gateway=RADIO_GATEWAY_PATH mocap=MOCAP_PATH planner=PLANNER_PATH
           roachlab=ROACHLAB_PATH)
roachlab_system_test(planner_failover_test SOURCE planner_failover_test.cpp LIBS roachlab_twin
  LABEL long TIMEOUT 300
  BINARIES radio_gateway=RADIO_GATEWAY_PATH mocap=MOCAP_PATH planner=PLANNER_PATH)
roachlab_system_test(gateway_failsafe_trials_test SOURCE gateway_failsafe_trials_test.cpp
  LIBS roachlab_twin LABEL long TIMEOUT 200
  BINARIES radio_gateway=RADIO_GATEWAY_PATH roachlab=ROACHLAB_PATH)
roachlab_system_test(planner_soak_test SOURCE planner_soak_test.cpp LABEL long TIMEOUT 400
  BINARIES sim=SIM_PATH radio_gateway=RADIO_GATEWAY_PATH mocap=MOCAP_PATH planner=PLANNER_PATH
           roachlab=ROACHLAB_PATH)

add_test(NAME system.mocap_multicast_in_a_network_namespace
  COMMAND "${CMAKE_CURRENT_SOURCE_DIR}/mocap_multicast_test.sh" $<TARGET_FILE:sim>
          $<TARGET_FILE:mocap> $<TARGET_FILE:roachlab> "${ROACHLAB_QOS_FILE}")
set_tests_properties(system.mocap_multicast_in_a_network_namespace PROPERTIES
  LABELS "system" TIMEOUT 60)

# The same MPC in lockstep and over DDS: cost within 20% on the straight and left paths (~8 min,
# label parity: outside deploy/run-tests.sh; ctest --test-dir build -L parity).
roachlab_system_test(planner_parity_test SOURCE planner_parity_test.cpp LIBS roachlab_data
  LABEL parity TIMEOUT 900
  BINARIES sim=SIM_PATH radio_gateway=RADIO_GATEWAY_PATH mocap=MOCAP_PATH planner=PLANNER_PATH)

# Multi-host: three lab hosts as network namespaces, started with deploy/lab (label multihost,
# ~2 min, kept out of the default run: ctest --test-dir build -L multihost). Needs root.
add_executable(multi_host_probe multi_host_probe.cpp)
target_link_libraries(multi_host_probe PRIVATE roachlab_runtime roachlab_warnings)
add_executable(multi_host_model multi_host_model.cpp)
target_link_libraries(multi_host_model PRIVATE roachlab_data roachlab_twin roachlab_vision
                                               CLI11::CLI11 roachlab_warnings)
add_test(NAME system.multi_host_netns
  COMMAND "${CMAKE_CURRENT_SOURCE_DIR}/multi_host_netns.sh" --build "${CMAKE_BINARY_DIR}"
          --probe $<TARGET_FILE:multi_host_probe> --model-tool $<TARGET_FILE:multi_host_model>)
set_tests_properties(system.multi_host_netns PROPERTIES LABELS "multihost" TIMEOUT 400)

roachlab_system_test(monitor_test SOURCE monitor_test.cpp LIBS roachlab_data
  BINARIES sim=SIM_PATH radio_gateway=RADIO_GATEWAY_PATH mocap=MOCAP_PATH planner=PLANNER_PATH
           roachlab=ROACHLAB_PATH)

# tshark's RTPS dissector on a loopback capture lists the same topics as `roachlab monitor`
# (own label; fails where tshark is not installed: deploy/packages.txt installs it).
add_test(NAME system.monitor_topics_seen_by_tshark
  COMMAND "${CMAKE_CURRENT_SOURCE_DIR}/monitor_tshark_test.sh" $<TARGET_FILE:sim>
          $<TARGET_FILE:radio_gateway> $<TARGET_FILE:mocap> $<TARGET_FILE:planner>
          $<TARGET_FILE:roachlab> "${ROACHLAB_QOS_FILE}")
set_tests_properties(system.monitor_topics_seen_by_tshark PROPERTIES
  LABELS "tshark" TIMEOUT 60)

# The monitor through a Fast DDS discovery server (ROS_DISCOVERY_SERVER), in a network namespace.
add_test(NAME system.monitor_through_a_discovery_server
  COMMAND "${CMAKE_CURRENT_SOURCE_DIR}/monitor_discovery_server_test.sh" $<TARGET_FILE:sim>
          $<TARGET_FILE:mocap> $<TARGET_FILE:roachlab> "${ROACHLAB_QOS_FILE}")
set_tests_properties(system.monitor_through_a_discovery_server PROPERTIES
  LABELS "system" TIMEOUT 60)

# Every data / learning verb of the CLI: main path and main error (tiny data, ~30 s).
add_test(NAME system.cli_verbs_main_paths_and_errors
  COMMAND "${CMAKE_CURRENT_SOURCE_DIR}/cli_verbs_test.sh" $<TARGET_FILE:roachlab>
          "${ROACHLAB_SHARED_DIR}/data/velociroach-lab")
set_tests_properties(system.cli_verbs_main_paths_and_errors PROPERTIES LABELS "system" TIMEOUT 180)

# `roachlab bag record | play | info` on the simulator stack, the files read by Foxglove's
# @mcap/core and decoded by @foxglove/omgidl-serialization (tests/js, installed by the test
# set-up; ~50 s).
add_test(NAME system.bag_record_play_info
  COMMAND "${CMAKE_CURRENT_SOURCE_DIR}/bag_test.sh" $<TARGET_FILE:roachlab> $<TARGET_FILE:sim>
          $<TARGET_FILE:radio_gateway> $<TARGET_FILE:mocap> $<TARGET_FILE:planner>
          "${PROJECT_SOURCE_DIR}/tests/js")
set_tests_properties(system.bag_record_play_info PROPERTIES LABELS "system" TIMEOUT 180)

# `roachlab foxglove` and the live page on the simulator stack: Foxglove's client
# (@foxglove/ws-protocol) and Debian's headless Chromium driven by puppeteer-core (tests/js,
# installed by the test set-up; ~40 s).
add_test(NAME system.live_view_foxglove_bridge
  COMMAND "${CMAKE_CURRENT_SOURCE_DIR}/live_view_test.sh" $<TARGET_FILE:roachlab> $<TARGET_FILE:sim>
          $<TARGET_FILE:radio_gateway> $<TARGET_FILE:mocap> $<TARGET_FILE:planner>
          "${PROJECT_SOURCE_DIR}/tests/js")
set_tests_properties(system.live_view_foxglove_bridge PROPERTIES LABELS "system" TIMEOUT 240)
