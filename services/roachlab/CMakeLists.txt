add_executable(roachlab main.cpp)
target_compile_definitions(roachlab PRIVATE ROACHLAB_VERSION="${PROJECT_VERSION}")
target_link_libraries(roachlab PRIVATE roachlab_runtime roachlab_warnings)
