# rov_firmware: the target binary. Everything but main() is in rov_firmware_lib so the unit
# tests drive the application, supervisor and loop arithmetic with HAL fakes.
find_package(Threads REQUIRED)

add_library(rov_firmware_lib STATIC
  src/app.cpp src/commands.cpp src/firmware_config.cpp src/rt_loop.cpp src/sd_notify.cpp src/supervisor.cpp
  src/telemetry.cpp)
target_include_directories(rov_firmware_lib PUBLIC src)
target_link_libraries(rov_firmware_lib PUBLIC rov_core rov_hal rov_config Threads::Threads PRIVATE rov_warnings)

# The commit goes into --version.
execute_process(COMMAND git -C ${PROJECT_SOURCE_DIR} rev-parse --short=12 HEAD
                OUTPUT_VARIABLE ROV_GIT_COMMIT OUTPUT_STRIP_TRAILING_WHITESPACE ERROR_QUIET)
if(NOT ROV_GIT_COMMIT)
  set(ROV_GIT_COMMIT unknown)
endif()

if(TARGET rov_hal_linux_can AND TARGET rov_hal_linux_serial)
  add_executable(rov_firmware src/main.cpp)
  target_link_libraries(rov_firmware PRIVATE rov_firmware_lib rov_hal_linux_can rov_hal_linux_serial rov_warnings)
  target_compile_definitions(rov_firmware PRIVATE ROV_VERSION="${PROJECT_VERSION}" ROV_GIT_COMMIT="${ROV_GIT_COMMIT}")
endif()
