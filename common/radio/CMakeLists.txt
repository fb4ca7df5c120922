# roachlab_radio: the radio gateway's logic (command gate / failsafe, robot link exchanges,
# telemetry conversion). No DDS: the service wires it to DDS and to the serial device.
add_library(roachlab_radio STATIC src/command_gate.cpp src/robot_link.cpp
                                  src/telemetry_converter.cpp)
add_library(roachlab::radio ALIAS roachlab_radio)
target_include_directories(roachlab_radio PUBLIC include)
target_link_libraries(roachlab_radio PUBLIC roachlab_idl roachlab_io roachlab_protocol
                                     PRIVATE roachlab_warnings)
