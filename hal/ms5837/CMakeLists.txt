# TE MS5837-30BA (Blue Robotics Bar30) depth sensor, the pure part: PROM CRC-4, first- and
# second-order compensation, the non-blocking conversion state machine over an abstract
# I2C bus, and the pressure -> depth conversion with surface calibration and plausibility
# gate (facts: hal/ms5837/DATASHEET.md). No OS headers, no heap, no exceptions: the core/
# purity check is reused here. The Linux i2c-dev backend is hal/linux_i2c.
add_library(rov_ms5837 STATIC
  src/ms5837.cpp
  src/depth_converter.cpp
  src/ms5837_machine.cpp)
target_include_directories(rov_ms5837 PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(rov_ms5837 PRIVATE rov_warnings)
target_compile_options(rov_ms5837 PRIVATE -fno-exceptions -fno-rtti)

file(GLOB_RECURSE ROV_MS5837_CHECKED_FILES CONFIGURE_DEPENDS
  ${CMAKE_CURRENT_SOURCE_DIR}/include/*.hpp ${CMAKE_CURRENT_SOURCE_DIR}/src/*.hpp
  ${CMAKE_CURRENT_SOURCE_DIR}/src/*.cpp)
set(ROV_MS5837_CHECK_SCRIPT ${PROJECT_SOURCE_DIR}/core/cmake/check_core.cmake)
if(EXISTS ${ROV_MS5837_CHECK_SCRIPT})
  set(ROV_MS5837_CHECK_STAMP ${CMAKE_CURRENT_BINARY_DIR}/ms5837_check.stamp)
  add_custom_command(
    OUTPUT ${ROV_MS5837_CHECK_STAMP}
    COMMAND ${CMAKE_COMMAND} -DROOT=${CMAKE_CURRENT_SOURCE_DIR} -DSTAMP=${ROV_MS5837_CHECK_STAMP}
            -P ${ROV_MS5837_CHECK_SCRIPT}
    DEPENDS ${ROV_MS5837_CHECKED_FILES} ${ROV_MS5837_CHECK_SCRIPT}
    COMMENT "Checking hal/ms5837 for OS, I/O, heap and exception use"
    VERBATIM)
  add_custom_target(rov_ms5837_check DEPENDS ${ROV_MS5837_CHECK_STAMP})
  add_dependencies(rov_ms5837 rov_ms5837_check)
endif()
