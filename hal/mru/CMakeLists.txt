# MRU telegram parsers (Kongsberg Seatex $PSXN NMEA and binary EM Attitude 3000), see
# hal/mru/PROTOCOL.md. Pure byte-stream code: no OS headers, no heap, no exceptions;
# the serial backend (termios/poll) wraps it. The core/ purity check is reused here.
add_library(rov_mru STATIC
  src/decimal.cpp
  src/psxn_parser.cpp
  src/em3000_parser.cpp
  src/mru_parser.cpp
  src/yaw_rate_estimator.cpp
  src/freeze_monitor.cpp)
target_include_directories(rov_mru PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(rov_mru PRIVATE rov_warnings)
target_compile_options(rov_mru PRIVATE -fno-exceptions -fno-rtti)

file(GLOB_RECURSE ROV_MRU_CHECKED_FILES CONFIGURE_DEPENDS
  ${CMAKE_CURRENT_SOURCE_DIR}/include/*.hpp ${CMAKE_CURRENT_SOURCE_DIR}/src/*.hpp
  ${CMAKE_CURRENT_SOURCE_DIR}/src/*.cpp)
set(ROV_MRU_CHECK_SCRIPT ${PROJECT_SOURCE_DIR}/core/cmake/check_core.cmake)
if(EXISTS ${ROV_MRU_CHECK_SCRIPT})
  set(ROV_MRU_CHECK_STAMP ${CMAKE_CURRENT_BINARY_DIR}/mru_check.stamp)
  add_custom_command(
    OUTPUT ${ROV_MRU_CHECK_STAMP}
    COMMAND ${CMAKE_COMMAND} -DROOT=${CMAKE_CURRENT_SOURCE_DIR} -DSTAMP=${ROV_MRU_CHECK_STAMP}
            -P ${ROV_MRU_CHECK_SCRIPT}
    DEPENDS ${ROV_MRU_CHECKED_FILES} ${ROV_MRU_CHECK_SCRIPT}
    COMMENT "Checking hal/mru for OS, I/O, heap and exception use"
    VERBATIM)
  add_custom_target(rov_mru_check DEPENDS ${ROV_MRU_CHECK_STAMP})
  add_dependencies(rov_mru rov_mru_check)
endif()
