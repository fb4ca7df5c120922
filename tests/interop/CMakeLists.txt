# Interop tier: another DDS vendor (Cyclone DDS, Debian cyclonedds-dev) reads our topics.
find_package(CycloneDDS QUIET)
if(NOT CycloneDDS_FOUND)
  message(WARNING "Cyclone DDS not found: the interop test is not built (deploy/setup.sh installs it)")
  return()
endif()

idlc_generate(TARGET roach_cyclone_types FILES "${PROJECT_SOURCE_DIR}/idl/roach.idl"
  DEFAULT_EXTENSIBILITY final)
add_executable(cyclone_sub cyclone_sub.c)
target_link_libraries(cyclone_sub PRIVATE roach_cyclone_types CycloneDDS::ddsc)

add_test(NAME interop.cyclone_reads_fastdds_motor_command
  COMMAND "${CMAKE_CURRENT_SOURCE_DIR}/run_cyclone_interop.sh" $<TARGET_FILE:dds_probe>
          $<TARGET_FILE:cyclone_sub> "${ROACHLAB_QOS_FILE}"
          "${CMAKE_CURRENT_SOURCE_DIR}/cyclone_loopback.xml" 123)
set_tests_properties(interop.cyclone_reads_fastdds_motor_command PROPERTIES
  LABELS "interop" TIMEOUT 90)
