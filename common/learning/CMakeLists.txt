# roachlab_learning: neural-network dynamics models (plain, image-conditioned, one-hot) and their
# training (hand-written backprop, Adam). Pure library: no process-level I/O except model files
# at paths the caller gives.
add_library(roachlab_learning STATIC
  src/ensemble.cpp
  src/folded.cpp
  src/frame.cpp
  src/model.cpp
  src/model_io.cpp
  src/normalizer.cpp
  src/training.cpp)
add_library(roachlab::learning ALIAS roachlab_learning)
target_include_directories(roachlab_learning PUBLIC include)
target_link_libraries(roachlab_learning PUBLIC Eigen3::Eigen Threads::Threads
                                        PRIVATE roachlab_core roachlab_warnings)
# Dense float math: -O3 on top of the build type (RelWithDebInfo is -O2).
# Threads: we split each batch's columns over std::threads ourselves (src/detail.hpp,
# parallel_chunks). Not OpenMP: its default spin-waiting made 2 threads 3x slower than 1 on this
# shared 2-core machine whenever other builds were running, and Eigen's OpenMP GEMM would make
# Eigen's templates differ between OpenMP and non-OpenMP translation units of one program.
# EIGEN_DONT_PARALLELIZE keeps Eigen single-threaded inside our chunks.
target_compile_options(roachlab_learning PRIVATE $<$<NOT:$<CONFIG:Debug>>:-O3>)
target_compile_definitions(roachlab_learning PRIVATE EIGEN_DONT_PARALLELIZE)

# GCC 12 reports false "-Wmaybe-uninitialized" inside its own AVX-512 intrinsic headers
# (_mm512_undefined_ps, GCC bug 105593, fixed in GCC 13) when Eigen's GEMM kernels are inlined
# with -march=native on an AVX-512 host. Only then, silence that one warning for our targets.
add_library(roachlab_learning_avx512_gcc12_workaround INTERFACE)
if(ROACHLAB_NATIVE AND CMAKE_CXX_COMPILER_ID STREQUAL "GNU"
   AND CMAKE_CXX_COMPILER_VERSION VERSION_LESS 13)
  target_compile_options(roachlab_learning_avx512_gcc12_workaround INTERFACE
                         -Wno-maybe-uninitialized)
endif()
target_link_libraries(roachlab_learning PRIVATE roachlab_learning_avx512_gcc12_workaround)
