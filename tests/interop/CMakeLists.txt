# Interop tier: another DDS vendor (Cyclone DDS, Debian cyclonedds-dev, its own idlc) and roachlab
# exchange every topic type in both directions, each side with the topic's QoS role.
# deploy/packages.txt installs Cyclone DDS; without it the tier is a failing test, not a silent gap.
find_package(CycloneDDS QUIET)
if(NOT CycloneDDS_FOUND)
  message(WARNING "Cyclone DDS not found: the interop tests fail (deploy/setup.sh installs it)")
  add_test(NAME interop.cyclone_dds_is_installed
    COMMAND ${CMAKE_COMMAND} -E echo "FAIL: Cyclone DDS (cyclonedds-dev, cyclonedds-tools) is not installed; run deploy/setup.sh")
  set_tests_properties(interop.cyclone_dds_is_installed PROPERTIES LABELS "interop"
    FAIL_REGULAR_EXPRESSION "FAIL")
  return()
endif()

idlc_generate(TARGET roach_cyclone_types FILES "${PROJECT_SOURCE_DIR}/idl/roach.idl"
  DEFAULT_EXTENSIBILITY final)

add_executable(cyclone_peer cyclone_peer.c)
target_include_directories(cyclone_peer PRIVATE "${ROACHLAB_SAMPLES_DIR}")
target_link_libraries(cyclone_peer PRIVATE roach_cyclone_types CycloneDDS::ddsc)
target_compile_options(cyclone_peer PRIVATE -Wall -Wextra -Wpedantic)
add_dependencies(cyclone_peer roachlab_samples_generated)

add_executable(fastdds_peer fastdds_peer.cpp)
target_link_libraries(fastdds_peer PRIVATE roachlab_runtime roachlab_test_samples roachlab_warnings)

foreach(_direction fastdds-to-cyclone cyclone-to-fastdds)
  if(_direction STREQUAL fastdds-to-cyclone)
    set(_name interop.cyclone_reads_every_fastdds_topic)
    set(_domain 73)
  else()
    set(_name interop.fastdds_reads_every_cyclone_topic)
    set(_domain 88)
  endif()
  add_test(NAME ${_name}
    COMMAND "${CMAKE_CURRENT_SOURCE_DIR}/run_interop.sh" $<TARGET_FILE:fastdds_peer>
            $<TARGET_FILE:cyclone_peer> "${ROACHLAB_QOS_FILE}"
            "${CMAKE_CURRENT_SOURCE_DIR}/cyclone_loopback.xml" ${_domain} ${_direction})
  set_tests_properties(${_name} PROPERTIES LABELS "interop" TIMEOUT 120)
endforeach()
