cmake_minimum_required(VERSION 3.22)
project(roachlab VERSION 0.1.0 LANGUAGES C CXX)

list(APPEND CMAKE_MODULE_PATH "${CMAKE_CURRENT_SOURCE_DIR}/cmake")
include(RoachlabOptions)

# ---- dependencies (all from Debian 12; deploy/setup.sh installs them) -------------------------
find_package(fastcdr REQUIRED)
find_package(fastrtps 2.9 REQUIRED)
find_package(Eigen3 3.4 REQUIRED NO_MODULE)
find_package(CLI11 REQUIRED)
find_package(Threads REQUIRED)

include(RoachlabIdl)

# Where the project's reference data lives (tests fail with a clear message when it is missing).
set(ROACHLAB_SHARED_DIR "${CMAKE_CURRENT_SOURCE_DIR}/../shared" CACHE PATH
    "Folder with the reference data (seeds/, reference/, data/)")
set(ROACHLAB_QOS_FILE "${CMAKE_CURRENT_SOURCE_DIR}/deploy/qos/roachlab_qos.xml")

# ---- topic types -----------------------------------------------------------------------------
add_subdirectory(idl)

# ---- libraries -------------------------------------------------------------------------------
add_subdirectory(common)

# ---- executables -----------------------------------------------------------------------------
add_subdirectory(services)

# ---- tests and benchmarks --------------------------------------------------------------------
if(ROACHLAB_BUILD_TESTS)
  enable_testing()
  add_subdirectory(tests)
endif()
