# Water Linked DVL A50 protocol code (facts: hal/dvl/PROTOCOL.md): line framer, JSON
# report parser (RapidJSON SAX, in situ, heap-free), serial wrz/wrp parser with CRC-8,
# validation, mounting rotation, DVL-clock mapping and the decoder that ties them to the
# HAL samples. Pure: no OS header, no I/O, no heap, no exceptions (the core/ check is
# reused); the Linux sockets and ttys live in hal/linux_tcp.
find_package(RapidJSON QUIET CONFIG)  # Debian rapidjson-dev (header-only)
if(NOT RapidJSON_FOUND AND NOT EXISTS /usr/include/rapidjson/reader.h)
  message(FATAL_ERROR "RapidJSON not found (the DVL's JSON protocol): apt-get install rapidjson-dev "
                      "(tests/install_deps.sh installs it)")
endif()

add_library(rov_dvl STATIC
  src/line_framer.cpp
  src/number.cpp
  src/validation.cpp
  src/mounting.cpp
  src/time_mapper.cpp
  src/json_parser.cpp
  src/serial_parser.cpp
  src/decoder.cpp)
target_include_directories(rov_dvl PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
if(RAPIDJSON_INCLUDE_DIRS)
  target_include_directories(rov_dvl SYSTEM PRIVATE ${RAPIDJSON_INCLUDE_DIRS})
endif()
target_link_libraries(rov_dvl PUBLIC rov_hal PRIVATE rov_warnings)
target_compile_options(rov_dvl PRIVATE -fno-exceptions -fno-rtti)

file(GLOB_RECURSE ROV_DVL_CHECKED_FILES CONFIGURE_DEPENDS
  ${CMAKE_CURRENT_SOURCE_DIR}/include/*.hpp ${CMAKE_CURRENT_SOURCE_DIR}/src/*.hpp
  ${CMAKE_CURRENT_SOURCE_DIR}/src/*.cpp)
set(ROV_DVL_CHECK_SCRIPT ${PROJECT_SOURCE_DIR}/core/cmake/check_core.cmake)
if(EXISTS ${ROV_DVL_CHECK_SCRIPT})
  set(ROV_DVL_CHECK_STAMP ${CMAKE_CURRENT_BINARY_DIR}/dvl_check.stamp)
  add_custom_command(
    OUTPUT ${ROV_DVL_CHECK_STAMP}
    COMMAND ${CMAKE_COMMAND} -DROOT=${CMAKE_CURRENT_SOURCE_DIR} -DSTAMP=${ROV_DVL_CHECK_STAMP}
            -P ${ROV_DVL_CHECK_SCRIPT}
    DEPENDS ${ROV_DVL_CHECKED_FILES} ${ROV_DVL_CHECK_SCRIPT}
    COMMENT "Checking hal/dvl for OS, I/O, heap and exception use"
    VERBATIM)
  add_custom_target(rov_dvl_check DEPENDS ${ROV_DVL_CHECK_STAMP})
  add_dependencies(rov_dvl rov_dvl_check)
endif()
