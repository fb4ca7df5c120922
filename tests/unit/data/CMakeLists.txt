# Unit tests for roachlab_data.
# The external-readability test runs Debian's python3 (python3-numpy) on a written data set.
find_program(ROACHLAB_DATA_PYTHON3 NAMES python3 PATHS /usr/bin NO_DEFAULT_PATH)
if(NOT ROACHLAB_DATA_PYTHON3)
  find_program(ROACHLAB_DATA_PYTHON3 NAMES python3)
endif()

roachlab_add_gtest(data_dataset_test SOURCES dataset_test.cpp LIBS roachlab_data LABELS unit)
roachlab_add_gtest(data_model_kinds_test SOURCES model_kinds_test.cpp LIBS roachlab_data LABELS unit)
target_compile_definitions(data_dataset_test PRIVATE
                           ROACHLAB_DATA_PYTHON3="${ROACHLAB_DATA_PYTHON3}")
roachlab_add_gtest(data_lab_import_test SOURCES lab_import_test.cpp LIBS roachlab_data
                   LABELS unit)
roachlab_add_gtest(data_collection_test SOURCES collection_test.cpp LIBS roachlab_data
                   LABELS unit)
roachlab_add_gtest(data_evaluation_test SOURCES evaluation_test.cpp LIBS roachlab_data
                   LABELS unit)
roachlab_add_gtest(data_calibration_test SOURCES calibration_test.cpp LIBS roachlab_data
                   LABELS unit)
roachlab_add_gtest(data_transfer_test SOURCES transfer_test.cpp LIBS roachlab_data LABELS unit)
roachlab_add_gtest(data_session_split_test SOURCES session_split_test.cpp LIBS roachlab_data
                   LABELS unit)
roachlab_add_gtest(data_lab_photos_test SOURCES lab_photos_test.cpp LIBS roachlab_data
                   LABELS unit)
