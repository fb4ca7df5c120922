# roachlab_radio: the radio gateway's logic (command gate / failsafe, robot link exchanges,
# telemetry conversion). No DDS and no device: the service wires it to both.
add_library(roachlab_radio STATIC src/command_gate.cpp)
add_library(roachlab::radio ALIAS roachlab_radio)
target_include_directories(roachlab_radio PUBLIC include)
target_link_libraries(roachlab_radio PUBLIC roachlab_idl PRIVATE roachlab_warnings)
