# roachlab_topic_inputs: RigidBodyPose / RobotTelemetry samples -> the closed loop's inputs (one
# conversion and one time base for the planner service and the recorder), and the recorder's
# per-tick logic. The IDL types only: no DDS endpoints, no process-level I/O.
add_library(roachlab_topic_inputs STATIC src/topic_inputs.cpp)
add_library(roachlab::topic_inputs ALIAS roachlab_topic_inputs)
target_include_directories(roachlab_topic_inputs PUBLIC include)
target_link_libraries(roachlab_topic_inputs PUBLIC roachlab_planning roachlab_state roachlab_idl
                                            PRIVATE roachlab_warnings)
