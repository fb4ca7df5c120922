include(RoachlabTesting)

add_library(roachlab_test_support STATIC support/shared_data.cpp support/process.cpp)
target_include_directories(roachlab_test_support PUBLIC support)
target_link_libraries(roachlab_test_support PUBLIC roachlab_idl roachlab_core_headers)
target_compile_definitions(roachlab_test_support
  PRIVATE ROACHLAB_SHARED_DIR_DEFAULT="${ROACHLAB_SHARED_DIR}")
target_link_libraries(roachlab_test_support PRIVATE roachlab_warnings)

# Fill / print code for a sample of every topic type, for Fast DDS (C++) and Cyclone DDS (C),
# generated from the IDL, the topic table and the QoS XML (support/gen_samples.py): the interop
# peers and the wire-format golden test use it, so a new field, type or QoS change is covered.
set(ROACHLAB_SAMPLES_DIR "${CMAKE_CURRENT_BINARY_DIR}/generated")
set(_topics_hpp "${PROJECT_SOURCE_DIR}/common/dds/include/roachlab/dds/topics.hpp")
add_custom_command(
  OUTPUT "${ROACHLAB_SAMPLES_DIR}/samples_cyclone.h" "${ROACHLAB_SAMPLES_DIR}/samples_fastdds.hpp"
  COMMAND ${CMAKE_COMMAND} -E make_directory "${ROACHLAB_SAMPLES_DIR}"
  COMMAND python3 "${CMAKE_CURRENT_SOURCE_DIR}/support/gen_samples.py"
          "${PROJECT_SOURCE_DIR}/idl/roach.idl" "${_topics_hpp}" "${ROACHLAB_QOS_FILE}"
          "${ROACHLAB_SAMPLES_DIR}"
  DEPENDS "${CMAKE_CURRENT_SOURCE_DIR}/support/gen_samples.py" "${PROJECT_SOURCE_DIR}/idl/roach.idl"
          "${_topics_hpp}" "${ROACHLAB_QOS_FILE}"
  COMMENT "Generating test samples of every topic type from roach.idl"
  VERBATIM)
add_custom_target(roachlab_samples_generated DEPENDS
  "${ROACHLAB_SAMPLES_DIR}/samples_cyclone.h" "${ROACHLAB_SAMPLES_DIR}/samples_fastdds.hpp")
# C++ side: link roachlab_test_samples; the C side adds ROACHLAB_SAMPLES_DIR to its includes.
add_library(roachlab_test_samples INTERFACE)
target_include_directories(roachlab_test_samples INTERFACE "${ROACHLAB_SAMPLES_DIR}")
target_link_libraries(roachlab_test_samples INTERFACE roachlab_dds)
add_dependencies(roachlab_test_samples roachlab_samples_generated)

add_subdirectory(unit/core)
add_subdirectory(unit/dds)
add_subdirectory(unit/bag)
add_subdirectory(unit/io)
add_subdirectory(unit/radio)
add_subdirectory(unit/mocap)
add_subdirectory(unit/state)
add_subdirectory(unit/twin)
add_subdirectory(unit/protocol)
add_subdirectory(unit/sim)
add_subdirectory(unit/vision)
add_subdirectory(unit/learning)
add_subdirectory(unit/data)
add_subdirectory(unit/planning)
add_subdirectory(unit/experiments)
add_subdirectory(unit/deploy)
add_subdirectory(unit/monitor)
add_subdirectory(unit/liveview)
add_subdirectory(unit/plot)
add_subdirectory(integration)
add_subdirectory(interop)
add_subdirectory(system)
add_subdirectory(fuzz)
if(ROACHLAB_BUILD_BENCHMARKS)
  add_subdirectory(bench)
endif()
