# rov_firmware as a MAVLink 2 vehicle seen by independent ground stations (pymavlink 2.4.49,
# MAVProxy 1.8.75 from the test venv) over UDP on loopback, its thrusters on vcan0 (label
# vcan_inner: vcan_can_suite runs them in the same VM boot as the other real-SocketCAN tests;
# they exit 77 without vcan0). Alone:
#   VCAN_RW_DIRS=$PWD tests/vcan/with_vcan.sh --vm -- ctest --test-dir build -R '^mavlink_' -V
if(TARGET rov_firmware)
  add_executable(udp_flood udp_flood.cpp)
  target_link_libraries(udp_flood PRIVATE rov_warnings)
  get_filename_component(_rov_py_dir ${ROV_TEST_PYTHON} DIRECTORY)
  foreach(t gcs mavproxy robustness)
    add_test(NAME mavlink_${t}
             COMMAND ${ROV_TEST_PYTHON} ${CMAKE_CURRENT_SOURCE_DIR}/mavlink_gcs.py ${t}
                     --firmware $<TARGET_FILE:rov_firmware>
                     --vehicle ${PROJECT_SOURCE_DIR}/sim_host/vehicles/bluerov2_heavy.toml
                     --esc-node ${PROJECT_SOURCE_DIR}/tests/vcan/can/esc_node.py
                     --can-scenarios ${PROJECT_SOURCE_DIR}/tests/vcan/can
                     --python ${ROV_TEST_PYTHON}
                     --mavproxy ${_rov_py_dir}/mavproxy.py
                     --flood $<TARGET_FILE:udp_flood>
                     --workdir ${CMAKE_CURRENT_BINARY_DIR}/${t})
    set_tests_properties(mavlink_${t} PROPERTIES LABELS vcan_inner SKIP_RETURN_CODE 77 RESOURCE_LOCK vcan0 TIMEOUT 300)
  endforeach()
endif()
