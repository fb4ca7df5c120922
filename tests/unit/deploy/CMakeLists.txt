# deploy/lab (the lab manifest tool): validation, the command lines it runs locally / in a network
# namespace / over ssh, process management with stand-in binaries, systemd rendering.
add_test(NAME unit.deploy_lab
  COMMAND /usr/bin/python3 "${CMAKE_CURRENT_SOURCE_DIR}/lab_test.py" -v)
set_tests_properties(unit.deploy_lab PROPERTIES LABELS "unit" TIMEOUT 60)
add_test(NAME unit.sim_lab_run_dir
  COMMAND bash "${CMAKE_CURRENT_SOURCE_DIR}/sim_lab_run_dir_test.sh"
          "${PROJECT_SOURCE_DIR}/deploy/sim-lab.sh")
set_tests_properties(unit.sim_lab_run_dir PROPERTIES LABELS "unit" TIMEOUT 60)
