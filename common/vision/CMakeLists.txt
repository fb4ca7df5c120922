# roachlab_vision: terrain image features (texture descriptor or an ONNX CNN through OpenCV dnn),
# the paper's fixed random projection and fitted normalisation, and their configuration file.
# Pure library: no process-level I/O except the model/config files at paths the caller gives.
find_package(OpenCV REQUIRED COMPONENTS core imgproc imgcodecs dnn)

add_library(roachlab_vision STATIC
  src/cnn.cpp
  src/config.cpp
  src/evaluation.cpp
  src/feature_extractor.cpp
  src/image_sequence.cpp
  src/onnx_tensor.cpp
  src/pipeline.cpp
  src/projection.cpp
  src/texture.cpp)
add_library(roachlab::vision ALIAS roachlab_vision)
target_include_directories(roachlab_vision PUBLIC include)
target_include_directories(roachlab_vision SYSTEM PUBLIC ${OpenCV_INCLUDE_DIRS})
target_link_libraries(roachlab_vision PUBLIC opencv_core opencv_imgproc opencv_imgcodecs opencv_dnn
                                      PRIVATE roachlab_warnings)
# Per-pixel loops: -O3 on top of the build type (RelWithDebInfo is -O2).
target_compile_options(roachlab_vision PRIVATE $<$<NOT:$<CONFIG:Debug>>:-O3>)
