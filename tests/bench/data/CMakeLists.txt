# Benchmarks and tools for roachlab_data (not run by ctest; docs/learning.md quotes their output).
#   data_collect_bench   200 simulator rollouts x 50 steps on one terrain, 2 threads: rollouts/s
#   real_data_eval       imports the real lab logs, trains plain (per terrain, joint), one-hot and
#                        image-conditioned models, prints k-step errors beside two baselines
add_executable(data_collect_bench collect_bench.cpp)
target_link_libraries(data_collect_bench PRIVATE roachlab_data roachlab_warnings)

add_executable(real_data_eval real_data_eval.cpp)
target_include_directories(real_data_eval PRIVATE ${PROJECT_SOURCE_DIR}/tests/support)
target_link_libraries(real_data_eval PRIVATE roachlab_data roachlab_core roachlab_warnings
                                             roachlab_learning_avx512_gcc12_workaround)
target_compile_definitions(real_data_eval PRIVATE
                           ROACHLAB_SHARED_DIR_DEFAULT="${ROACHLAB_SHARED_DIR}")

# session_split_eval   model options (multi-step loss, early stopping, ...) on the real logs split
#                      by recording session in time, three seeds, beside the paper's plain model
add_executable(session_split_eval session_split_eval.cpp)
target_include_directories(session_split_eval PRIVATE ${PROJECT_SOURCE_DIR}/tests/support)
target_link_libraries(session_split_eval PRIVATE roachlab_data roachlab_core roachlab_warnings
                                                 roachlab_learning_avx512_gcc12_workaround)
target_compile_definitions(session_split_eval PRIVATE
                           ROACHLAB_SHARED_DIR_DEFAULT="${ROACHLAB_SHARED_DIR}")

# onpolicy_rounds      on-policy aggregation in the simulator: R rounds of MPC runs added to the
#                      data and the model retrained, closed-loop cost per round (paired)
add_executable(onpolicy_rounds onpolicy_rounds.cpp)
target_include_directories(onpolicy_rounds PRIVATE ${PROJECT_SOURCE_DIR}/tests/support)
target_link_libraries(onpolicy_rounds PRIVATE roachlab_data roachlab_experiments roachlab_warnings
                                              roachlab_learning_avx512_gcc12_workaround)
