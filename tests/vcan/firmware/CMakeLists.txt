# rov_firmware itself on vcan0. Label vcan_wip: not yet reliable in the emulated VM (the Python
# ESC node misses the 300 ms liveness under TCG), so it is not part of vcan_can_suite; run it with
#   VCAN_RW_DIRS=$PWD tests/vcan/with_vcan.sh --vm -- ctest --test-dir build -L vcan_wip
# Simulated MRU on a pty, dronecan ESC node, candump from outside.
if(TARGET rov_firmware)
  add_test(NAME vcan_firmware
           COMMAND ${ROV_TEST_PYTHON} ${CMAKE_CURRENT_SOURCE_DIR}/firmware_on_vcan.py
                   --firmware $<TARGET_FILE:rov_firmware>
                   --vehicle ${PROJECT_SOURCE_DIR}/sim_host/vehicles/bluerov2_heavy.toml
                   --esc-node ${PROJECT_SOURCE_DIR}/tests/vcan/can/esc_node.py
                   --can-scenarios ${PROJECT_SOURCE_DIR}/tests/vcan/can
                   --python ${ROV_TEST_PYTHON}
                   --workdir ${CMAKE_CURRENT_BINARY_DIR}/run)
  set_tests_properties(vcan_firmware PROPERTIES LABELS vcan_wip SKIP_RETURN_CODE 77 RESOURCE_LOCK vcan0 TIMEOUT 400)
endif()
