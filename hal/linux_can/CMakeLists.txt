# Linux SocketCAN backend of the thruster bus: DroneCAN ESCs (RawCommand out, esc.Status and NodeStatus
# in) over a non-blocking CAN_RAW socket. Uses the pure codec in hal/dronecan.
add_library(rov_hal_linux_can STATIC
  src/dronecan_thruster_bus.cpp
  src/socket_can.cpp)
target_include_directories(rov_hal_linux_can PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_compile_features(rov_hal_linux_can PUBLIC cxx_std_17)
target_link_libraries(rov_hal_linux_can PUBLIC rov_hal rov_dronecan PRIVATE rov_warnings)
