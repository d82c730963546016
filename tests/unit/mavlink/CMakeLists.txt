# The operator link: MAVLink protocol code (hal/mavlink), the parameter table, the link glue
# against a fake port and transport, the [pilot]/[mavlink] configuration tables, the UDP
# transport on loopback, and a cross-check against pymavlink (an independent implementation).
if(TARGET rov_mavlink)
  rov_add_gtest(test_mavlink LABEL unit SOURCES test_mavlink_protocol.cpp LIBS rov_mavlink)
endif()
if(TARGET rov_mavlink AND TARGET rov_firmware_lib)
  rov_add_gtest(test_operator_link LABEL unit
    SOURCES test_operator_link.cpp test_params.cpp ${CMAKE_CURRENT_SOURCE_DIR}/../firmware/test_link_config.cpp
    LIBS rov_firmware_lib)
  target_include_directories(test_operator_link PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
  target_compile_definitions(test_operator_link PRIVATE ROV_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
endif()
if(TARGET rov_hal_linux_udp)
  rov_add_gtest(test_udp_link LABEL unit SOURCES test_udp_link.cpp LIBS rov_hal_linux_udp)
  target_include_directories(test_udp_link PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
endif()

# pymavlink <-> our receiver and encoder: the script makes packets with pymavlink, the tool
# decodes them with our receiver and answers with our encoder/link, the script checks both.
if(TARGET rov_mavlink AND TARGET rov_firmware_lib)
  add_executable(mavlink_cross_tool mavlink_cross_tool.cpp)
  target_link_libraries(mavlink_cross_tool PRIVATE rov_firmware_lib rov_warnings)
  add_dependencies(rov_tests_unit mavlink_cross_tool)
  add_test(NAME mavlink_pymavlink_cross
    COMMAND ${ROV_TEST_PYTHON} ${CMAKE_CURRENT_SOURCE_DIR}/pymavlink_cross.py ${CMAKE_CROSSCOMPILING_EMULATOR}
            $<TARGET_FILE:mavlink_cross_tool>)
  set_tests_properties(mavlink_pymavlink_cross PROPERTIES LABELS unit)
endif()
