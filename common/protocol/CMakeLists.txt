# roachlab_protocol: pure codecs for the robot radio link (XBee API frames, VelociRoACH payloads)
# and OptiTrack NatNet. No I/O; every decoder returns Result<T> on bad input (docs/protocols.md).
add_library(roachlab_protocol STATIC
  src/result.cpp
  src/bytes.cpp
  src/xbee.cpp
  src/robot_payload.cpp
  src/natnet.cpp)
add_library(roachlab::protocol ALIAS roachlab_protocol)
target_include_directories(roachlab_protocol PUBLIC include)
target_compile_features(roachlab_protocol PUBLIC cxx_std_17)
target_link_libraries(roachlab_protocol PUBLIC roachlab_core_headers PRIVATE roachlab_warnings)
