add_executable(planner main.cpp planner_node.cpp)
target_link_libraries(planner PRIVATE roachlab_planning roachlab_planner_options
                                      roachlab_topic_inputs roachlab_plot roachlab_runtime
                                      roachlab_warnings)
