# Host-in-the-loop (sim_host/hil): unit tests of the simulator's pure parts (label unit),
# and the real rov_firmware flying `rov_sim hil` on vcan0 (label hil_inner, expects vcan0,
# exits 77 without it). The outer test hil_suite (label hil) runs every hil_inner test in
# ONE VM boot through tests/vcan/with_vcan.sh. The 60 s latency run is label hil_latency,
# not in CI:
#   VCAN_RW_DIRS=$PWD tests/vcan/with_vcan.sh -- ctest --test-dir build -L ^hil_latency$ -V
rov_add_gtest(test_hil_units LABEL unit SOURCES test_hil_units.cpp LIBS rov_hil_lib rov_mru)

# The simulated MRU's bytes parsed by pynmea2 (an independent NMEA implementation).
add_executable(hil_psxn_dump hil_psxn_dump.cpp)
target_link_libraries(hil_psxn_dump PRIVATE rov_hil_lib rov_warnings)
add_dependencies(rov_tests_unit hil_psxn_dump)
add_test(NAME hil_psxn_pynmea2
         COMMAND ${ROV_TEST_PYTHON} ${CMAKE_CURRENT_SOURCE_DIR}/psxn_pynmea2.py ${CMAKE_CROSSCOMPILING_EMULATOR}
                 $<TARGET_FILE:hil_psxn_dump>)
set_tests_properties(hil_psxn_pynmea2 PROPERTIES LABELS unit SKIP_RETURN_CODE 77 TIMEOUT 60)

if(TARGET rov_firmware)
  set(_hil_args --rov-sim $<TARGET_FILE:rov_sim> --firmware $<TARGET_FILE:rov_firmware>
                --can-scenarios ${PROJECT_SOURCE_DIR}/tests/vcan/can --workdir ${CMAKE_CURRENT_BINARY_DIR}/run)
  set(_hil_py ${ROV_TEST_PYTHON} ${CMAKE_CURRENT_SOURCE_DIR}/hil_vcan.py)
  add_test(NAME hil_attitude
           COMMAND ${_hil_py} attitude --scenario ${PROJECT_SOURCE_DIR}/sim_host/scenarios/hil_attitude.toml ${_hil_args})
  add_test(NAME hil_drills COMMAND ${_hil_py} drills --scenario ${CMAKE_CURRENT_SOURCE_DIR}/hil_drills.toml ${_hil_args})
  add_test(NAME hil_case_vi
           COMMAND ${_hil_py} case_vi --scenario ${PROJECT_SOURCE_DIR}/sim_host/scenarios/hil_case_vi.toml ${_hil_args})
  add_test(NAME hil_faults COMMAND ${_hil_py} faults --scenario ${CMAKE_CURRENT_SOURCE_DIR}/hil_faults.toml ${_hil_args})
  # A pilot flight: rov_sim hil --mavlink plays QGroundControl (tests/hil/hil_pilot.py).
  add_test(NAME hil_pilot
           COMMAND ${ROV_TEST_PYTHON} ${CMAKE_CURRENT_SOURCE_DIR}/hil_pilot.py --scenario ${CMAKE_CURRENT_SOURCE_DIR}/hil_pilot.toml
                   --rov-sim $<TARGET_FILE:rov_sim> --firmware $<TARGET_FILE:rov_firmware>
                   --can-scenarios ${PROJECT_SOURCE_DIR}/tests/vcan/can --workdir ${CMAKE_CURRENT_BINARY_DIR}/run)
  # The Bar30 through the kernel's i2c-stub: rov_sim hil --depth-i2c auto, the firmware's own
  # MS5837 driver on the same /dev/i2c-N (skips, 77, without the stub adapter).
  add_test(NAME hil_depth COMMAND ${_hil_py} depth --scenario ${CMAKE_CURRENT_SOURCE_DIR}/hil_depth.toml ${_hil_args})
  # ALT_HOLD and POSHOLD flown by the pilot's sticks on the navigation estimate (Bar30 on the
  # i2c-stub, the simulated A50 over TCP), the three sensor faults and their fallbacks.
  add_test(NAME hil_modes
           COMMAND ${ROV_TEST_PYTHON} ${CMAKE_CURRENT_SOURCE_DIR}/hil_modes.py --scenario ${CMAKE_CURRENT_SOURCE_DIR}/hil_modes.toml
                   --rov-sim $<TARGET_FILE:rov_sim> --firmware $<TARGET_FILE:rov_firmware>
                   --can-scenarios ${PROJECT_SOURCE_DIR}/tests/vcan/can --workdir ${CMAKE_CURRENT_BINARY_DIR}/run)
  # The 1 m depth step in ALT_HOLD on the stub Bar30 against `rov_sim scenario` of the same file.
  add_test(NAME hil_depth_step
           COMMAND ${_hil_py} depth_step --scenario ${CMAKE_CURRENT_SOURCE_DIR}/hil_depth_step.toml ${_hil_args})
  set_tests_properties(hil_attitude hil_drills hil_case_vi hil_faults hil_pilot hil_depth hil_modes hil_depth_step PROPERTIES
    LABELS hil_inner SKIP_RETURN_CODE 77 RESOURCE_LOCK vcan0 TIMEOUT 300)
  add_test(NAME hil_latency
           COMMAND ${_hil_py} latency --scenario ${CMAKE_CURRENT_SOURCE_DIR}/hil_latency.toml ${_hil_args})
  set_tests_properties(hil_latency PROPERTIES LABELS hil_latency SKIP_RETURN_CODE 77 RESOURCE_LOCK vcan0 TIMEOUT 600)
  # Case VI with the timer trigger, to compare with hil_case_vi (trigger mru) in the same boot.
  add_test(NAME hil_case_vi_timer
           COMMAND ${_hil_py} case_vi --trigger timer --scenario ${PROJECT_SOURCE_DIR}/sim_host/scenarios/hil_case_vi.toml ${_hil_args})
  set_tests_properties(hil_case_vi_timer PROPERTIES LABELS hil_latency SKIP_RETURN_CODE 77 RESOURCE_LOCK vcan0 TIMEOUT 300)

  # POSHOLD in a 0.3 m/s current with the shipped law (issue 21): 155 s, label hil_sea, by hand:
  #   VCAN_RW_DIRS=$PWD tests/vcan/with_vcan.sh --vm -- ctest --test-dir build -L ^hil_sea$ -V
  add_test(NAME hil_poshold_current
           COMMAND ${ROV_TEST_PYTHON} ${CMAKE_CURRENT_SOURCE_DIR}/hil_poshold_current.py
                   --scenario ${CMAKE_CURRENT_SOURCE_DIR}/hil_poshold_current.toml
                   --rov-sim $<TARGET_FILE:rov_sim> --firmware $<TARGET_FILE:rov_firmware>
                   --can-scenarios ${PROJECT_SOURCE_DIR}/tests/vcan/can --workdir ${CMAKE_CURRENT_BINARY_DIR}/run)
  set_tests_properties(hil_poshold_current PROPERTIES LABELS hil_sea SKIP_RETURN_CODE 77 RESOURCE_LOCK vcan0 TIMEOUT 600)

  add_test(NAME hil_suite
           COMMAND ${PROJECT_SOURCE_DIR}/tests/vcan/with_vcan.sh --auto -- ${CMAKE_CTEST_COMMAND}
                   --test-dir ${CMAKE_BINARY_DIR} -L ^hil_inner$ --output-on-failure)
  set_tests_properties(hil_suite PROPERTIES
    LABELS hil
    RESOURCE_LOCK vcan_vm
    TIMEOUT 900
    ENVIRONMENT "VCAN_VM_TIMEOUT=840;VCAN_RW_DIRS=${PROJECT_SOURCE_DIR}:${CMAKE_BINARY_DIR}")
endif()

# The HIL pilot (sim_host/hil/pilot.hpp): loader, schedule (label unit), and its MAVLink
# packets decoded by pymavlink, an independent implementation (skips without pymavlink).
rov_add_gtest(test_hil_pilot LABEL unit SOURCES test_hil_pilot.cpp LIBS rov_hil_lib)
target_compile_definitions(test_hil_pilot PRIVATE ROV_TEST_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
add_executable(hil_pilot_dump hil_pilot_dump.cpp)
target_link_libraries(hil_pilot_dump PRIVATE rov_hil_lib rov_warnings)
add_dependencies(rov_tests_unit hil_pilot_dump)
foreach(_pf hil_pilot pilot_packets)
  add_test(NAME hil_pilot_pymavlink_${_pf}
           COMMAND ${ROV_TEST_PYTHON} ${CMAKE_CURRENT_SOURCE_DIR}/pilot_pymavlink.py ${CMAKE_CURRENT_SOURCE_DIR}/${_pf}.toml
                   ${CMAKE_CROSSCOMPILING_EMULATOR} $<TARGET_FILE:hil_pilot_dump>)
  set_tests_properties(hil_pilot_pymavlink_${_pf} PROPERTIES LABELS unit SKIP_RETURN_CODE 77 TIMEOUT 60)
endforeach()
