# roachlab_cli_checks: the flag validators every executable uses (header-only).
add_library(roachlab_cli_checks INTERFACE)
target_include_directories(roachlab_cli_checks INTERFACE include)
target_link_libraries(roachlab_cli_checks INTERFACE CLI11::CLI11)

# roachlab_runtime: what every executable's main() uses (flags, config, signals, log sink).
add_library(roachlab_runtime STATIC src/service_app.cpp src/progress.cpp)
add_library(roachlab::runtime ALIAS roachlab_runtime)
target_include_directories(roachlab_runtime PUBLIC include)
target_compile_definitions(roachlab_runtime PRIVATE
  ROACHLAB_DEFAULT_QOS_FILE="${ROACHLAB_QOS_FILE}")
target_link_libraries(roachlab_runtime PUBLIC roachlab_dds roachlab_cli_checks CLI11::CLI11 Threads::Threads
                                       PRIVATE roachlab_warnings)
