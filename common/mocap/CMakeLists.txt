# roachlab_mocap: NatNet frames -> RigidBodyPose in the world frame (the mocap service's logic).
add_library(roachlab_mocap STATIC
  src/frame_converter.cpp
  src/source_filter.cpp)
add_library(roachlab::mocap ALIAS roachlab_mocap)
target_include_directories(roachlab_mocap PUBLIC include)
target_link_libraries(roachlab_mocap PUBLIC roachlab_idl roachlab_protocol PRIVATE roachlab_warnings)
