# Benchmarks for roachlab_learning (not run by ctest; docs/learning.md quotes their figures).
#   learning_forward_bench   Google Benchmark: batched forward passes at MPC batch sizes
#   learning_train_bench     trains the plain model on 10,000 synthetic samples x 50 epochs and
#                            prints time and validation loss; --export DIR writes the data set,
#                            initial weights and batch order for torch_reference.py
add_executable(learning_forward_bench forward_bench.cpp)
target_link_libraries(learning_forward_bench PRIVATE roachlab_learning benchmark::benchmark
                                                     roachlab_warnings
                                                     roachlab_learning_avx512_gcc12_workaround)

add_executable(learning_train_bench train_bench.cpp)
target_include_directories(learning_train_bench PRIVATE
                           "${PROJECT_SOURCE_DIR}/tests/unit/learning")
target_link_libraries(learning_train_bench PRIVATE roachlab_learning roachlab_warnings
                                                   roachlab_learning_avx512_gcc12_workaround)
