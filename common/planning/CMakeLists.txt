# roachlab_planning: paths, the paper's path cost, controllers (random-shooting MPC, differential
# drive, exploration, stop), the closed-loop step shared by the runner and the planner service,
# and the lockstep closed-loop runner against the simulator. Pure library: no DDS, no
# process-level I/O except waypoint files at paths the caller gives.
add_library(roachlab_planning STATIC
  src/baselines.cpp
  src/closed_loop.cpp
  src/controller.cpp
  src/correction.cpp
  src/cost.cpp
  src/critics.cpp
  src/motion_model.cpp
  src/mpc.cpp
  src/paths.cpp
  src/registry.cpp
  src/rollout.cpp
  src/runner.cpp
  src/sampler.cpp)
add_library(roachlab::planning ALIAS roachlab_planning)
target_include_directories(roachlab_planning PUBLIC include)
target_link_libraries(roachlab_planning
  PUBLIC roachlab_learning roachlab_state roachlab_sim Eigen3::Eigen
  PRIVATE roachlab_core roachlab_warnings roachlab_learning_avx512_gcc12_workaround)
# The rollout loop is dense float math like roachlab_learning: -O3 on top of the build type, and
# the same single-threaded Eigen (no Eigen OpenMP GEMM; identical template instantiations).
target_compile_options(roachlab_planning PRIVATE $<$<NOT:$<CONFIG:Debug>>:-O3>)
target_compile_definitions(roachlab_planning PRIVATE EIGEN_DONT_PARALLELIZE)
