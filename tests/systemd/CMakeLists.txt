# The packaged service under a real systemd (label systemd): the amd64 package of this build and
# a newer release of it, installed in a VM booted with systemd as PID 1 (tests/vcan/with_vcan.sh
# --systemd, the vcan tier's kernel and VM cache), flown by `rov_sim hil`, watchdog, crash,
# upgrade, configuration error and stop checked from outside (tests/systemd/service_test.py).
if(TARGET rov_firmware AND TARGET rov_sim)
  add_test(NAME systemd_service
           COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/run_tier.sh ${CMAKE_BINARY_DIR} ${ROV_TEST_PYTHON} $<TARGET_FILE:rov_sim>)
  set_tests_properties(systemd_service PROPERTIES
    LABELS systemd
    RESOURCE_LOCK vcan_vm
    SKIP_RETURN_CODE 77
    TIMEOUT 900
    ENVIRONMENT "VCAN_VM_TIMEOUT=800;VCAN_RW_DIRS=${PROJECT_SOURCE_DIR}:${CMAKE_BINARY_DIR}")
endif()
