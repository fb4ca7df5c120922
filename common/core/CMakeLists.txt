add_library(roachlab_core STATIC src/json_text.cpp src/json_value.cpp src/log.cpp)
add_library(roachlab::core ALIAS roachlab_core)
target_include_directories(roachlab_core PUBLIC include)
target_link_libraries(roachlab_core PRIVATE roachlab_warnings)
# Header-only part (robot_constants.hpp, splitmix64.hpp) for libraries that need nothing else,
# such as the pure protocol codecs.
add_library(roachlab_core_headers INTERFACE)
target_include_directories(roachlab_core_headers INTERFACE include)
