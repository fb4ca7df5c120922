# Executables: services (thin main.cpp + adapter) and the roachlab command-line entry point.
add_subdirectory(runtime)   # roachlab_runtime: flags, config file, signals for service mains
add_subdirectory(radio_gateway)  # MotorCommand -> XBee radio -> RobotTelemetry
add_subdirectory(mocap)     # OptiTrack NatNet -> RigidBodyPose
add_subdirectory(sim)       # the simulator twin: radio pty, NatNet server, camera
add_subdirectory(vision_features)  # camera -> TerrainFeatures
add_subdirectory(planner_options)  # --planner NAME and the planning flags (planner, follow)
add_subdirectory(planner)   # MPC / differential drive / explore at 10 Hz -> MotorCommand
add_subdirectory(roachlab)  # the `roachlab <verb>` entry point
