find_package(OpenCV REQUIRED COMPONENTS core imgproc imgcodecs)
add_executable(roachlab main.cpp experiments_verb.cpp learning_verbs.cpp monitor_verbs.cpp
                        record_verb.cpp security_verb.cpp bag_verb.cpp
                        foxglove_verb.cpp)
target_compile_definitions(roachlab PRIVATE ROACHLAB_VERSION="${PROJECT_VERSION}"
  ROACHLAB_WEB_DIR="${CMAKE_CURRENT_SOURCE_DIR}/web")
# The Foxglove bridge: websocketpp on standalone asio (Debian's libwebsocketpp-dev, libasio-dev).
find_path(WEBSOCKETPP_INCLUDE_DIR websocketpp/server.hpp REQUIRED)
find_path(ASIO_INCLUDE_DIR asio.hpp REQUIRED)
find_package(Threads REQUIRED)
target_include_directories(roachlab SYSTEM PRIVATE ${WEBSOCKETPP_INCLUDE_DIR} ${ASIO_INCLUDE_DIR})
target_include_directories(roachlab SYSTEM PRIVATE ${OpenCV_INCLUDE_DIRS})
target_link_libraries(roachlab PRIVATE roachlab_runtime roachlab_data roachlab_planning
                                       roachlab_planner_options roachlab_topic_inputs
                                       roachlab_experiments roachlab_monitor roachlab_bag
                                       roachlab_idl_text roachlab_liveview Threads::Threads
                                       ${OpenCV_LIBS} roachlab_warnings)
