# roachlab_liveview: the Foxglove WebSocket protocol (server side, no sockets) and the derived
# views (robot, trail, paths, commands, status) that `roachlab foxglove` serves.
add_library(roachlab_liveview STATIC src/foxglove_protocol.cpp src/views.cpp)
add_library(roachlab::liveview ALIAS roachlab_liveview)
target_include_directories(roachlab_liveview PUBLIC include)
target_link_libraries(roachlab_liveview PUBLIC roachlab_idl roachlab_core PRIVATE roachlab_dds roachlab_warnings)
