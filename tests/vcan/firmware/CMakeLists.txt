# rov_firmware itself on vcan0 (label vcan_inner: vcan_can_suite runs it in the same VM boot as the
# thruster-bus tests). Simulated MRU on a pty, an ESC node whose frames the dronecan package
# serializes, candump from outside. Alone:
#   VCAN_RW_DIRS=$PWD tests/vcan/with_vcan.sh -- ctest --test-dir build -R vcan_firmware
if(TARGET rov_firmware)
  add_test(NAME vcan_firmware
           COMMAND ${ROV_TEST_PYTHON} ${CMAKE_CURRENT_SOURCE_DIR}/firmware_on_vcan.py
                   --firmware $<TARGET_FILE:rov_firmware>
                   --vehicle ${PROJECT_SOURCE_DIR}/sim_host/vehicles/bluerov2_heavy.toml
                   --esc-node ${PROJECT_SOURCE_DIR}/tests/vcan/can/esc_node.py
                   --can-scenarios ${PROJECT_SOURCE_DIR}/tests/vcan/can
                   --python ${ROV_TEST_PYTHON}
                   --workdir ${CMAKE_CURRENT_BINARY_DIR}/run)
  set_tests_properties(vcan_firmware PROPERTIES LABELS vcan_inner SKIP_RETURN_CODE 77 RESOURCE_LOCK vcan0 TIMEOUT 400)
endif()
