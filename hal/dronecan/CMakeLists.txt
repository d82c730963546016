# DroneCAN (UAVCAN v0) codec: CAN ids, bit packing, float16, transfer CRC, message encoders/decoders
# and a multi-frame receiver. Pure and allocation-free: no OS headers, no heap, no exceptions.
add_library(rov_dronecan STATIC
  src/bits.cpp
  src/can.cpp
  src/crc.cpp
  src/float16.cpp
  src/messages.cpp
  src/receiver.cpp
  src/transfer.cpp)
target_include_directories(rov_dronecan PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_compile_features(rov_dronecan PUBLIC cxx_std_17)
target_link_libraries(rov_dronecan PRIVATE rov_warnings)
