# Water Linked DVL A50 protocol code (hal/dvl): framer, CRC-8 and serial sentences, JSON
# reports, validation, mounting rotation, time mapping, decoder (hal/dvl/PROTOCOL.md).
if(NOT TARGET rov_dvl)
  return()
endif()
rov_add_gtest(test_dvl LABEL unit
  SOURCES test_line_framer.cpp test_serial.cpp test_json.cpp test_mounting.cpp test_time_mapper.cpp
          test_decoder.cpp ${PROJECT_SOURCE_DIR}/tests/support/alloc_counter.cpp
  LIBS rov_dvl)
target_include_directories(test_dvl PRIVATE ${CMAKE_CURRENT_SOURCE_DIR} ${PROJECT_SOURCE_DIR}/tests/support)
# The libFuzzer harness is tests/fuzz/fuzz_dvl.cpp.
