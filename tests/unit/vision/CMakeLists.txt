# Unit tests for roachlab_vision. The real-photo and ONNX tests read ../shared and Debian's
# libonnx-testdata (/usr/share/libonnx-testdata/data, override with ROACHLAB_ONNX_TESTDATA) and
# fail with a message naming the path when either is missing.
roachlab_add_gtest(vision_texture_test SOURCES texture_test.cpp LIBS roachlab_vision LABELS unit)
roachlab_add_gtest(vision_projection_test SOURCES projection_test.cpp LIBS roachlab_vision
                   LABELS unit)
roachlab_add_gtest(vision_config_test SOURCES config_test.cpp LIBS roachlab_vision LABELS unit)
roachlab_add_gtest(vision_pipeline_test SOURCES pipeline_test.cpp LIBS roachlab_vision
                   LABELS unit)
roachlab_add_gtest(vision_onnx_test SOURCES onnx_test.cpp LIBS roachlab_vision LABELS unit)
roachlab_add_gtest(vision_real_images_test SOURCES real_images_test.cpp LIBS roachlab_vision
                   LABELS unit)
roachlab_add_gtest(vision_image_sequence_test SOURCES image_sequence_test.cpp LIBS roachlab_vision
                   LABELS unit)
