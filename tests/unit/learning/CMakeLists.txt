# Unit tests for roachlab_learning.
foreach(name models gradients model_io training ensemble)
  roachlab_add_gtest(learning_${name}_test SOURCES ${name}_test.cpp LIBS roachlab_learning
                     LABELS unit)
  target_link_libraries(learning_${name}_test PRIVATE roachlab_learning_avx512_gcc12_workaround)
endforeach()
