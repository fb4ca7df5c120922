# Build options and compiler flags shared by every roachlab target.

option(ROACHLAB_SANITIZE "Build with AddressSanitizer + UndefinedBehaviorSanitizer" OFF)
option(ROACHLAB_WERROR "Treat warnings in project code as errors" OFF)
option(ROACHLAB_BUILD_TESTS "Build the test suites" ON)
option(ROACHLAB_BUILD_BENCHMARKS "Build the benchmarks (Google Benchmark)" ON)
option(ROACHLAB_BUILD_FUZZERS "Build libFuzzer targets (needs clang)" OFF)

set(CMAKE_CXX_STANDARD 17)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_POSITION_INDEPENDENT_CODE ON)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)

if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE RelWithDebInfo CACHE STRING "Build type" FORCE)
endif()

# Warning set for project code. Generated code (fastddsgen) links roachlab_generated_flags instead.
add_library(roachlab_warnings INTERFACE)
target_compile_options(roachlab_warnings INTERFACE -Wall -Wextra -Wpedantic -Wshadow
                                                   -Wnon-virtual-dtor -Wcast-align)
if(ROACHLAB_WERROR)
  target_compile_options(roachlab_warnings INTERFACE -Werror)
endif()

if(ROACHLAB_SANITIZE)
  message(STATUS "roachlab: AddressSanitizer + UndefinedBehaviorSanitizer enabled")
  add_compile_options(-fsanitize=address,undefined -fno-omit-frame-pointer
                      -fno-sanitize-recover=undefined)
  add_link_options(-fsanitize=address,undefined)
endif()

# RelWithDebInfo defaults to -O2; the MPC rollouts and training are dense float math, so allow
# the compiler to use the host's vector units (on by default: every lab machine builds its own
# checkout with deploy/setup.sh; set OFF for binaries that must run on other CPUs).
option(ROACHLAB_NATIVE "Compile with -march=native (this machine's vector units; binaries are not portable)" ON)
if(ROACHLAB_NATIVE)
  add_compile_options(-march=native)
endif()
