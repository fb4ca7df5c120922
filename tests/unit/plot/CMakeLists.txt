find_package(OpenCV REQUIRED COMPONENTS core imgcodecs)
roachlab_add_gtest(plot_png_test SOURCES png_test.cpp LIBS roachlab_plot opencv_core opencv_imgcodecs)
target_include_directories(plot_png_test SYSTEM PRIVATE ${OpenCV_INCLUDE_DIRS})
