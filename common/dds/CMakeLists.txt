add_library(roachlab_dds STATIC src/participant.cpp src/describe.cpp src/status_reporter.cpp
                          src/security.cpp src/serialized.cpp)
add_library(roachlab::dds ALIAS roachlab_dds)
target_include_directories(roachlab_dds PUBLIC include)
target_link_libraries(roachlab_dds PUBLIC roachlab_idl roachlab_core fastrtps fastcdr
                                   PRIVATE roachlab_warnings)
