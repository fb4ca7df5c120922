# roachlab_state: the 24-value robot state (layout, assembly from mocap + telemetry).
add_library(roachlab_state STATIC src/state.cpp)
add_library(roachlab::state ALIAS roachlab_state)
target_include_directories(roachlab_state PUBLIC include)
target_link_libraries(roachlab_state PRIVATE roachlab_core_headers roachlab_warnings)
