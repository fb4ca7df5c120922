# roachlab_data: the on-disk rollout data set (meta.json + structured steps.npy), the importer of
# the real lab logs, lockstep random-policy collection in the simulator, and k-step evaluation of
# dynamics models against baselines. Pure library: no process-level I/O except files at paths
# the caller gives.
find_package(Threads REQUIRED)

add_library(roachlab_data STATIC
  src/calibration.cpp
  src/collection.cpp
  src/dataset.cpp
  src/dataset_files.cpp
  src/dataset_meta.cpp
  src/dataset_writer.cpp
  src/durable_files.cpp
  src/evaluation.cpp
  src/lab_import.cpp
  src/lab_photos.cpp
  src/model_kinds.cpp
  src/npy_format.cpp
  src/session_split.cpp
  src/training_data.cpp
  src/transfer.cpp)
add_library(roachlab::data ALIAS roachlab_data)
target_include_directories(roachlab_data PUBLIC include PRIVATE src)
target_link_libraries(roachlab_data
  PUBLIC roachlab_state roachlab_learning roachlab_sim roachlab_vision roachlab_planning
  PRIVATE roachlab_core roachlab_warnings Threads::Threads)
