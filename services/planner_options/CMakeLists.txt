#The planner's command-line options (--planner NAME and the planning settings), shared by the
#planner service and `roachlab follow`.
add_library(roachlab_planner_options STATIC planner_options.cpp)
    target_include_directories(roachlab_planner_options PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
        target_link_libraries(roachlab_planner_options PUBLIC roachlab_planning roachlab_cli_checks CLI11::CLI11 PRIVATE
                                  roachlab_warnings)
