# Linux UDP transport of the operator link (MAVLink over the tether): a non-blocking UDP socket,
# recvmmsg within a per-cycle budget, non-blocking sendto. Implements rov::mavlink::DatagramTransport.
add_library(rov_hal_linux_udp STATIC src/udp_link.cpp)
target_include_directories(rov_hal_linux_udp PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_compile_features(rov_hal_linux_udp PUBLIC cxx_std_17)
target_link_libraries(rov_hal_linux_udp PUBLIC rov_hal rov_mavlink PRIVATE rov_warnings)
