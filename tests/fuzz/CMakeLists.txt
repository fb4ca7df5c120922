# libFuzzer targets for roachlab_protocol (ROACHLAB_BUILD_FUZZERS=ON, clang only): see README.md.
#   CC=clang-14 CXX=clang++-14 cmake -S . -B build-fuzz -G Ninja -DROACHLAB_BUILD_FUZZERS=ON
#   ninja -C build-fuzz -j1 fuzz_xbee_deframer fuzz_robot_payload fuzz_natnet fuzz_mcap_reader
#   ctest --test-dir build-fuzz -L fuzz-smoke
if(NOT ROACHLAB_BUILD_FUZZERS)
  return()
endif()
if(NOT CMAKE_CXX_COMPILER_ID MATCHES "Clang")
  message(FATAL_ERROR
    "ROACHLAB_BUILD_FUZZERS=ON needs clang (libFuzzer), but the C++ compiler is "
    "${CMAKE_CXX_COMPILER_ID} (${CMAKE_CXX_COMPILER}). Configure a separate build directory:\n"
    "  CC=clang-14 CXX=clang++-14 cmake -S ${PROJECT_SOURCE_DIR} -B build-fuzz -G Ninja "
    "-DROACHLAB_BUILD_FUZZERS=ON")
endif()

# The fuzzers link a coverage-instrumented copy of roachlab_protocol built from the same
# source list, so the regular library stays uninstrumented (and usable by ordinary tests).
set(ROACHLAB_FUZZ_FLAGS -fsanitize=fuzzer-no-link,address,undefined
                        -fno-sanitize-recover=undefined -fno-omit-frame-pointer)
get_target_property(_protocol_dir roachlab_protocol SOURCE_DIR)
get_target_property(_protocol_sources roachlab_protocol SOURCES)
list(TRANSFORM _protocol_sources PREPEND "${_protocol_dir}/")
add_library(roachlab_protocol_fuzzcov STATIC ${_protocol_sources})
target_include_directories(roachlab_protocol_fuzzcov PUBLIC "${_protocol_dir}/include")
target_compile_options(roachlab_protocol_fuzzcov PRIVATE ${ROACHLAB_FUZZ_FLAGS})
target_link_libraries(roachlab_protocol_fuzzcov PUBLIC roachlab_core_headers PRIVATE roachlab_warnings)

set(_captures "${ROACHLAB_SHARED_DIR}/data/natnet-captures")
set(_work "${CMAKE_CURRENT_BINARY_DIR}/corpus")
set(_artifacts "${CMAKE_CURRENT_BINARY_DIR}/artifacts/")
file(MAKE_DIRECTORY "${_artifacts}")

# The same for roachlab_bag (the MCAP reader).
find_package(ZLIB REQUIRED)
get_target_property(_bag_dir roachlab_bag SOURCE_DIR)
get_target_property(_bag_sources roachlab_bag SOURCES)
list(TRANSFORM _bag_sources PREPEND "${_bag_dir}/")
add_library(roachlab_bag_fuzzcov STATIC ${_bag_sources})
target_include_directories(roachlab_bag_fuzzcov PUBLIC "${_bag_dir}/include")
target_compile_options(roachlab_bag_fuzzcov PRIVATE ${ROACHLAB_FUZZ_FLAGS})
target_link_libraries(roachlab_bag_fuzzcov PRIVATE PkgConfig::ZSTD ZLIB::ZLIB roachlab_warnings)

# roachlab_add_fuzzer(<name> <source> SEEDS <dir>...)
# Adds the fuzzer and a ctest smoke run (label fuzz-smoke): 20000 runs starting from the seed
# folders (read only; new inputs go to the build tree's corpus/<name>).
function(roachlab_add_fuzzer name source)
  cmake_parse_arguments(ARG "" "LIB" "SEEDS;REQUIRED_FILES" ${ARGN})
  if(NOT ARG_LIB)
    set(ARG_LIB roachlab_protocol_fuzzcov)
  endif()
  add_executable(${name} ${source})
  target_compile_options(${name} PRIVATE ${ROACHLAB_FUZZ_FLAGS})
  target_link_options(${name} PRIVATE -fsanitize=fuzzer,address,undefined)
  target_link_libraries(${name} PRIVATE ${ARG_LIB} roachlab_warnings)
  file(MAKE_DIRECTORY "${_work}/${name}")
  add_test(NAME fuzz_smoke_${name}
    COMMAND ${name} -runs=20000 -seed=1 -max_len=4096 -print_final_stats=1
            -artifact_prefix=${_artifacts}${name}- "${_work}/${name}" ${ARG_SEEDS})
  set_tests_properties(fuzz_smoke_${name} PROPERTIES LABELS fuzz-smoke TIMEOUT 300)
  if(ARG_REQUIRED_FILES)
    set_tests_properties(fuzz_smoke_${name} PROPERTIES REQUIRED_FILES "${ARG_REQUIRED_FILES}")
  endif()
endfunction()

roachlab_add_fuzzer(fuzz_xbee_deframer fuzz_xbee_deframer.cpp
  SEEDS "${CMAKE_CURRENT_SOURCE_DIR}/corpus/xbee")
roachlab_add_fuzzer(fuzz_robot_payload fuzz_robot_payload.cpp
  SEEDS "${CMAKE_CURRENT_SOURCE_DIR}/corpus/robot")
roachlab_add_fuzzer(fuzz_natnet fuzz_natnet.cpp
  SEEDS "${_captures}" "${CMAKE_CURRENT_SOURCE_DIR}/corpus/natnet"
  REQUIRED_FILES "${_captures}/mocapframe_packet_v3.bin")
roachlab_add_fuzzer(fuzz_mcap_reader fuzz_mcap_reader.cpp LIB roachlab_bag_fuzzcov
  SEEDS "${CMAKE_CURRENT_SOURCE_DIR}/corpus/mcap")
