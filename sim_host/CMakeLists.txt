# Simulated plant (used by the simulator HAL backend) and the rov_sim host binary.
add_library(rov_plant STATIC plant/yaw_plant.cpp plant/vehicle_plant.cpp plant/nav_sensor_models.cpp
            plant/environment.cpp)
target_include_directories(rov_plant PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/plant)
target_link_libraries(rov_plant PUBLIC rov_core PRIVATE rov_warnings)

# Everything of rov_sim except main(), so tests and benchmarks drive the same code.
add_library(rov_sim_lib STATIC src/paper.cpp src/nyquist.cpp src/atomic_file.cpp src/scenario.cpp src/nav_feed.cpp
            src/pilot_schedule.cpp)
target_include_directories(rov_sim_lib PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/src)
# rov_firmware_lib: the firmware's navigation source (NavMotionSource) for scenarios with [nav], and its
# application (FirmwareApp) for scenarios with [[pilot]] rows.
target_link_libraries(rov_sim_lib PUBLIC rov_core rov_hal rov_hal_sim rov_config rov_firmware_lib PRIVATE rov_warnings)

add_executable(rov_sim src/main.cpp src/campaign.cpp src/run_plot.cpp)
target_link_libraries(rov_sim PRIVATE rov_sim_lib rov_warnings)
target_compile_definitions(rov_sim PRIVATE ROV_SIM_PLOT_DIR_DEFAULT="${CMAKE_CURRENT_SOURCE_DIR}/plot")

# Host-in-the-loop: the simulated vehicle's ESC nodes on SocketCAN and its MRU on a pty,
# for a real rov_firmware (`rov_sim hil`, sim_host/hil/hil_sim.hpp).
# The pilot (hil/pilot.hpp, --mavlink) encodes with the MAVLink C library generated from the
# pinned pymavlink (hal/mavlink: rov_mavlink_c), not with the firmware's own link code.
add_library(rov_hil_lib STATIC hil/mru_out.cpp hil/esc_bus.cpp hil/faults.cpp hil/pilot.cpp hil/dvl_server.cpp hil/endpoint.cpp hil/hil_sim.cpp
                               hil/hil_main.cpp hil/depth_i2c.cpp)
target_include_directories(rov_hil_lib PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/hil)
target_link_libraries(rov_hil_lib PUBLIC rov_sim_lib rov_plant rov_config rov_dronecan rov_hal_linux_can
                      rov_hal_linux_serial PRIVATE rov_warnings rov_mavlink_c)
# The simulated Bar30's registers for i2c-stub (hil/ms5837_stub.hpp): pure, on hal/ms5837's CRC
# and compensation; the Linux writer is hil/depth_i2c.cpp (--depth-i2c).
add_library(rov_hil_ms5837_stub STATIC hil/ms5837_stub.cpp)
target_include_directories(rov_hil_ms5837_stub PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/hil)
target_link_libraries(rov_hil_ms5837_stub PUBLIC rov_ms5837 PRIVATE rov_warnings)
target_compile_options(rov_hil_ms5837_stub PRIVATE -fno-exceptions -fno-rtti)
target_link_libraries(rov_hil_lib PUBLIC rov_hil_ms5837_stub)
find_package(Threads REQUIRED)
target_link_libraries(rov_hil_lib PUBLIC Threads::Threads)
target_link_libraries(rov_sim PRIVATE rov_hil_lib)
target_compile_definitions(rov_sim PRIVATE
  ROV_SIM_DEFAULT_VEHICLE="${CMAKE_CURRENT_SOURCE_DIR}/vehicles/bluerov2_heavy.toml")
