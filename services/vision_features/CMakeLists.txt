find_package(OpenCV REQUIRED COMPONENTS core imgproc imgcodecs videoio)
add_executable(vision_features main.cpp features_node.cpp)
target_include_directories(vision_features SYSTEM PRIVATE ${OpenCV_INCLUDE_DIRS})
target_link_libraries(vision_features PRIVATE roachlab_vision roachlab_runtime ${OpenCV_LIBS}
                                              roachlab_warnings)
