# Real-SocketCAN tests of the DroneCAN thruster bus (hal/linux_can), label vcan_inner: they expect vcan0
# and exit 77 (skip) without it. The outer test vcan_can_suite (label vcan) runs them all in one VM.
add_executable(can_bus_driver can_bus_driver.cpp)
target_link_libraries(can_bus_driver PRIVATE rov_hal_linux_can rov_warnings)

foreach(scenario rawcommand telemetry silence flood error_frames write_zero)
  add_test(NAME vcan_can_${scenario}
           COMMAND ${ROV_TEST_PYTHON} ${CMAKE_CURRENT_SOURCE_DIR}/can_scenarios.py ${scenario}
                   --driver $<TARGET_FILE:can_bus_driver>
                   --esc-node ${CMAKE_CURRENT_SOURCE_DIR}/esc_node.py
                   --python ${ROV_TEST_PYTHON}
                   --workdir ${CMAKE_CURRENT_BINARY_DIR}/${scenario})
  set_tests_properties(vcan_can_${scenario} PROPERTIES
    LABELS vcan_inner
    SKIP_RETURN_CODE 77
    RESOURCE_LOCK vcan0
    TIMEOUT 180)
endforeach()

add_test(NAME vcan_can_suite
         COMMAND ${ROV_WITH_VCAN} --auto -- ${CMAKE_CTEST_COMMAND} --test-dir ${CMAKE_BINARY_DIR}
                 -L ^vcan_inner$ --output-on-failure)
set_tests_properties(vcan_can_suite PROPERTIES
  LABELS vcan
  RESOURCE_LOCK vcan_vm
  TIMEOUT 900
  ENVIRONMENT "VCAN_VM_TIMEOUT=840;${ROV_VCAN_ENV}")
