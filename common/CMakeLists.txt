# Libraries. Each subfolder is one library with include/roachlab/<area>/ headers; none of them
# does process-level I/O (argv, signals, files chosen by the process, stdout), so tests and tools
# can link them freely.
add_subdirectory(core)      # roachlab_core: time, logging sink
add_subdirectory(dds)       # roachlab_dds: participant, QoS profiles, typed endpoints, topics
add_subdirectory(bag)       # roachlab_bag: MCAP files (write, read) for recordings of the topics
add_subdirectory(io)        # roachlab_io: serial ports, pseudo-terminals, UDP sockets
add_subdirectory(protocol)  # roachlab_protocol: XBee API frames, robot payloads, NatNet
add_subdirectory(state)     # roachlab_state: the 24-value robot state and its assembly
add_subdirectory(mocap)     # roachlab_mocap: NatNet frames -> RigidBodyPose (mocap service logic)
add_subdirectory(radio)     # roachlab_radio: radio gateway logic (failsafe, link, telemetry)
add_subdirectory(sim)       # roachlab_sim: MuJoCo VelociRoACH + firmware, lockstep
add_subdirectory(twin)      # roachlab_twin: wire-level emulations of the robot radio, NatNet, camera
add_subdirectory(vision)    # roachlab_vision: terrain features
add_subdirectory(learning)  # roachlab_learning: dynamics models and training
add_subdirectory(planning)  # roachlab_planning: paths, cost, MPC and baseline controllers
add_subdirectory(topic_inputs)  # roachlab_topic_inputs: pose / telemetry topics -> loop inputs
add_subdirectory(data)      # roachlab_data: datasets, import, collection, evaluation
add_subdirectory(plot)      # roachlab_plot: PNG charts (paths, bars, lines) without imgcodecs
add_subdirectory(monitor)   # roachlab_monitor: discovery graph, QoS checks, topic statistics, JSON
add_subdirectory(liveview)  # roachlab_liveview: Foxglove WebSocket protocol, derived views for viewers
add_subdirectory(experiments)  # roachlab_experiments: the paper's evaluation suite and report
