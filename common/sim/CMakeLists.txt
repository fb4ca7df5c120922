# roachlab_sim: lockstep MuJoCo model of the VelociRoACH + its onboard firmware (no DDS, no clock).
find_package(mujoco REQUIRED)

add_library(roachlab_sim STATIC
  src/firmware.cpp
  src/hfield_contact.cpp
  src/mjcf.cpp
  src/simulator.cpp
  src/terrain.cpp)
add_library(roachlab::sim ALIAS roachlab_sim)
target_include_directories(roachlab_sim PUBLIC include PRIVATE src)
target_link_libraries(roachlab_sim PUBLIC roachlab_core_headers PRIVATE roachlab_core roachlab_warnings mujoco::mujoco)
