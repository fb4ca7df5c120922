# roachlab_twin: the simulator twin's wire-level emulations (robot radio, NatNet server, camera).
add_library(roachlab_twin STATIC src/robot_radio_emulator.cpp src/sim_robot_backend.cpp
                                 src/realtime_twin.cpp src/natnet_server.cpp src/terrain_camera.cpp)
find_package(OpenCV REQUIRED COMPONENTS core imgproc)
add_library(roachlab::twin ALIAS roachlab_twin)
target_include_directories(roachlab_twin PUBLIC include)
target_include_directories(roachlab_twin SYSTEM PUBLIC ${OpenCV_INCLUDE_DIRS})
target_link_libraries(roachlab_twin PUBLIC roachlab_protocol roachlab_sim roachlab_io Threads::Threads ${OpenCV_LIBS} PRIVATE roachlab_warnings)
