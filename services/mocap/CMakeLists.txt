add_executable(mocap main.cpp mocap_node.cpp)
target_link_libraries(mocap PRIVATE roachlab_mocap roachlab_io roachlab_runtime roachlab_warnings)
