# roachlab_bag: MCAP files (writer, crash-tolerant reader) for `roachlab bag`. No DDS here: the
# verb wires DDS topics to it.
find_package(PkgConfig REQUIRED)
pkg_check_modules(ZSTD REQUIRED IMPORTED_TARGET GLOBAL libzstd)
find_package(ZLIB REQUIRED)

add_library(roachlab_bag STATIC src/mcap_writer.cpp src/mcap_reader.cpp
                         src/playback.cpp)
add_library(roachlab::bag ALIAS roachlab_bag)
target_include_directories(roachlab_bag PUBLIC include)
target_link_libraries(roachlab_bag PRIVATE PkgConfig::ZSTD ZLIB::ZLIB roachlab_warnings)
