# SocketCAN thruster bus (hal/linux_can): pure logic through a fake CanIo, and open() on a host without CAN.
rov_add_gtest(test_linux_can LABEL unit SOURCES test_thruster_bus.cpp LIBS rov_hal_linux_can)

# Zero heap allocations in write()/poll() (alloc_counter.cpp goes into exactly one binary: this one).
set(_rov_test_support ${CMAKE_CURRENT_SOURCE_DIR}/../../support)
rov_add_gtest(test_linux_can_no_alloc LABEL unit
  SOURCES test_no_alloc.cpp ${_rov_test_support}/alloc_counter.cpp
  LIBS rov_hal_linux_can)
target_include_directories(test_linux_can_no_alloc PRIVATE ${_rov_test_support})
