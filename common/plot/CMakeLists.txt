# roachlab_plot: PNG charts (paths, bars, lines) drawn with OpenCV imgproc and written by its own
# zlib PNG encoder, so that the real-time planner can plot without imgcodecs' ~120 libraries.
find_package(OpenCV REQUIRED COMPONENTS core imgproc)
find_package(ZLIB REQUIRED)

add_library(roachlab_plot STATIC
  src/plot.cpp
  src/png.cpp)
add_library(roachlab::plot ALIAS roachlab_plot)
target_include_directories(roachlab_plot PUBLIC include)
target_include_directories(roachlab_plot SYSTEM PRIVATE ${OpenCV_INCLUDE_DIRS})
target_link_libraries(roachlab_plot
  PUBLIC roachlab_planning
  PRIVATE opencv_core opencv_imgproc ZLIB::ZLIB roachlab_warnings)
