# deploy/lab (the lab manifest tool): validation, the command lines it runs locally / in a network
# namespace / over ssh, process management with stand-in binaries, systemd rendering.
add_test(NAME unit.deploy_lab
  COMMAND /usr/bin/python3 "${CMAKE_CURRENT_SOURCE_DIR}/test_lab.py" -v)
set_tests_properties(unit.deploy_lab PROPERTIES LABELS "unit" TIMEOUT 60)
