add_library(roachlab_monitor STATIC src/qos.cpp src/stats.cpp src/graph.cpp src/json.cpp
                                    src/monitor.cpp)
add_library(roachlab::monitor ALIAS roachlab_monitor)
target_include_directories(roachlab_monitor PUBLIC include)
target_link_libraries(roachlab_monitor PUBLIC roachlab_dds roachlab_core PRIVATE roachlab_warnings)
