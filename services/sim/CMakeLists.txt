add_executable(sim main.cpp sim_node.cpp)
target_link_libraries(sim PRIVATE roachlab_twin roachlab_runtime roachlab_warnings)
