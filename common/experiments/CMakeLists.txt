# roachlab_experiments: the paper's evaluation reproduced in the lockstep simulator (collection,
# training, the four experiments, run in parallel) and its report (markdown tables, CSV, PNG
# charts). Pure library: writes only the report folder the caller gives.
find_package(OpenCV REQUIRED COMPONENTS core imgproc imgcodecs)
find_package(Threads REQUIRED)

add_library(roachlab_experiments STATIC
  src/report.cpp
  src/suite.cpp)
add_library(roachlab::experiments ALIAS roachlab_experiments)
target_include_directories(roachlab_experiments PUBLIC include)
target_include_directories(roachlab_experiments SYSTEM PRIVATE ${OpenCV_INCLUDE_DIRS})
target_link_libraries(roachlab_experiments
  PUBLIC roachlab_planning roachlab_learning roachlab_sim roachlab_plot
  PRIVATE roachlab_data roachlab_vision roachlab_twin ${OpenCV_LIBS} Threads::Threads
          roachlab_core roachlab_warnings)
