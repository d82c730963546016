# Core (controller algorithm), HAL glue and simulator pieces against closed-form answers.
rov_add_gtest(test_core LABEL unit
  SOURCES core/test_reference_model.cpp core/test_rmd_filter.cpp core/test_mrac.cpp core/test_angle.cpp
          core/test_six_dof.cpp core/test_disturbance.cpp
  LIBS rov_core)
target_compile_definitions(test_core PRIVATE EIGEN_NO_MALLOC)

# The zero-allocation test counts every allocation of its own process.
rov_add_gtest(test_no_alloc LABEL unit
  SOURCES core/test_no_alloc.cpp ${PROJECT_SOURCE_DIR}/tests/support/alloc_counter.cpp
  LIBS rov_core)
target_include_directories(test_no_alloc PRIVATE ${PROJECT_SOURCE_DIR}/tests/support)

rov_add_gtest(test_hal_cycle LABEL unit SOURCES hal/test_control_cycle.cpp LIBS rov_hal)
rov_add_gtest(test_plant LABEL unit SOURCES sim/test_plant.cpp sim/test_environment.cpp LIBS rov_plant)
# Simulated navigation sensors (sim_host/plant/nav_sensor_models) and the DVL A50 endpoint of
# rov_sim hil (sim_host/hil/dvl_server); its reports over real TCP parsed by Python's json module.
rov_add_gtest(test_nav_sensors LABEL unit SOURCES sim/test_nav_sensors.cpp sim/test_dvl_server.cpp LIBS rov_hil_lib)
target_compile_definitions(test_nav_sensors PRIVATE ROV_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
add_executable(dvl_server_probe sim/dvl_server_probe.cpp)
target_link_libraries(dvl_server_probe PRIVATE rov_hil_lib rov_warnings)
add_dependencies(rov_tests_unit dvl_server_probe)
add_test(NAME dvl_server_json
         COMMAND ${ROV_TEST_PYTHON} ${CMAKE_CURRENT_SOURCE_DIR}/sim/dvl_server_json.py ${CMAKE_CROSSCOMPILING_EMULATOR}
                 $<TARGET_FILE:dvl_server_probe>)
set_tests_properties(dvl_server_json PROPERTIES LABELS unit TIMEOUT 60)
rov_add_gtest(test_csv_writer LABEL unit SOURCES sim/test_csv_writer.cpp LIBS rov_sim_lib)
# The simulated Bar30 of rov_sim hil --depth-i2c (sim_host/hil/ms5837_stub): PROM, counts, and
# the firmware's own driver reading them through an emulated i2c-stub chip.
if(TARGET rov_hal_linux_i2c)
  rov_add_gtest(test_ms5837_stub LABEL unit SOURCES sim/test_ms5837_stub.cpp LIBS rov_hil_ms5837_stub rov_hal_linux_i2c)
endif()

rov_add_gtest(test_config LABEL unit SOURCES config/test_config_errors.cpp config/test_ardusub_signs.cpp
  LIBS rov_sim_lib rov_config)
target_compile_definitions(test_config PRIVATE ROV_SOURCE_DIR="${PROJECT_SOURCE_DIR}")

rov_add_gtest(test_firmware LABEL unit SOURCES firmware/test_firmware.cpp firmware/test_sd_notify.cpp
  firmware/test_motor_test.cpp firmware/test_telemetry_rotation.cpp firmware/test_nav_source.cpp
  firmware/test_estimate_store.cpp firmware/test_esc_follow.cpp LIBS rov_firmware_lib)
target_compile_definitions(test_firmware PRIVATE ROV_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
rov_add_gtest(test_cycle_scheduler LABEL unit SOURCES firmware/test_cycle_scheduler.cpp LIBS rov_firmware_lib)

# The sample -> frames path (MRU parse, controller step + allocation, DroneCAN frames; the fixture
# of tests/bench/bench_sample_path) allocates nothing per cycle (alloc_counter.cpp: its own binary).
if(TARGET rov_hal_linux_can AND TARGET rov_mru)
  rov_add_gtest(test_sample_path_alloc LABEL unit
    SOURCES firmware/test_sample_path_alloc.cpp ${PROJECT_SOURCE_DIR}/tests/support/alloc_counter.cpp
    LIBS rov_firmware_lib rov_mru rov_hal_linux_can rov_hal_linux_serial)
  target_include_directories(test_sample_path_alloc PRIVATE ${PROJECT_SOURCE_DIR}/tests/support
                                                            ${PROJECT_SOURCE_DIR}/tests/bench)
  target_compile_definitions(test_sample_path_alloc PRIVATE ROV_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
endif()

# --version's commit is refreshed at build time, and only when it changed
# (firmware/cmake/git_version.cmake against a scratch git repository).
add_test(NAME firmware_version_header
  COMMAND ${CMAKE_COMMAND} -DSCRIPT=${PROJECT_SOURCE_DIR}/firmware/cmake/git_version.cmake
          -DWORK=${CMAKE_CURRENT_BINARY_DIR}/firmware_version_header
          -P ${CMAKE_CURRENT_SOURCE_DIR}/firmware/test_version_header.cmake)
set_tests_properties(firmware_version_header PROPERTIES LABELS unit)

# The build-time check of core/ must catch what it is for, and pass clean code.
add_test(NAME core_check_catches_violations
  COMMAND ${CMAKE_COMMAND} -DROOT=${CMAKE_CURRENT_SOURCE_DIR}/core_check/bad
          -P ${PROJECT_SOURCE_DIR}/core/cmake/check_core.cmake)
set_tests_properties(core_check_catches_violations PROPERTIES LABELS unit
  PASS_REGULAR_EXPRESSION "forbidden header #include <iostream>.*forbidden header #include <sys/time.h>.*forbidden header #include <thread>.*forbidden 'new'.*forbidden 'malloc'.*forbidden 'throw'")
add_test(NAME core_check_passes_clean_code
  COMMAND ${CMAKE_COMMAND} -DROOT=${CMAKE_CURRENT_SOURCE_DIR}/core_check/good
          -P ${PROJECT_SOURCE_DIR}/core/cmake/check_core.cmake)
set_tests_properties(core_check_passes_clean_code PROPERTIES LABELS unit)
add_test(NAME core_check_passes_core
  COMMAND ${CMAKE_COMMAND} -DROOT=${PROJECT_SOURCE_DIR}/core -P ${PROJECT_SOURCE_DIR}/core/cmake/check_core.cmake)
set_tests_properties(core_check_passes_core PROPERTIES LABELS unit)

# Protocol libraries and their tests (present once their work has landed).
foreach(dir mru dronecan linux_serial linux_can mavlink ms5837 linux_i2c dvl linux_tcp nav)
  if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/${dir}/CMakeLists.txt)
    add_subdirectory(${dir})
  endif()
endforeach()

# Pilot modes, buttons, link failsafes (pure policy) and the operator face of the app.
rov_add_gtest(test_pilot LABEL unit SOURCES firmware/test_pilot.cpp LIBS rov_firmware_lib)
target_compile_definitions(test_pilot PRIVATE ROV_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
