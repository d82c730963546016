# The controller core on bare metal: a Cortex-M7 image of the single-precision
# instantiations, built freestanding with arm-none-eabi-g++. A project of its own (only
# core/include and Eigen), so none of the host-only parts (HAL backends, simulator, tests)
# is configured. From the repository root:
#   cmake -S core/baremetal --preset cortex-m7 && cmake --build build-cross-cortex-m7
# (toolchains/arm-none-eabi-cortex-m7.cmake; tests/cross/run_cross.sh runs both).
#
# The build fails when
#   - the float templates are not warning-clean (-Wall ... -Wdouble-promotion -Werror);
#   - the image pulls in the heap, exceptions or stdio (check_image.cmake, with
#     arm-none-eabi-nm on the linked ELF);
#   - .data + .bss + the stack do not fit the RAM of cortex_m7.ld.
# and it prints the flash and RAM use (arm-none-eabi-size).
cmake_minimum_required(VERSION 3.22)
project(rov_core_baremetal LANGUAGES CXX)

if(NOT CMAKE_CROSSCOMPILING OR NOT CMAKE_SYSTEM_PROCESSOR STREQUAL "cortex-m7")
  message(FATAL_ERROR "core/baremetal is for the Cortex-M7 toolchain: "
                      "cmake -S core/baremetal --preset cortex-m7")
endif()

set(CMAKE_CXX_STANDARD 17)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)

find_package(Eigen3 3.4 REQUIRED NO_MODULE)  # header-only; comes in as -isystem

# The core headers (overridable to try a patched copy of core/include).
set(ROV_CORE_INCLUDE ${CMAKE_CURRENT_SOURCE_DIR}/../include CACHE PATH "core headers (rov/core/*.hpp)")
set(ROV_M7_LINKER_SCRIPT ${CMAKE_CURRENT_SOURCE_DIR}/cortex_m7.ld)

add_executable(rov_core_m7 main.cpp startup.cpp)
set_target_properties(rov_core_m7 PROPERTIES SUFFIX ".elf")
target_include_directories(rov_core_m7 PRIVATE ${ROV_CORE_INCLUDE})
target_link_libraries(rov_core_m7 PRIVATE Eigen3::Eigen)
target_compile_options(rov_core_m7 PRIVATE
  -Os -g
  -ffreestanding -fno-exceptions -fno-rtti -fno-threadsafe-statics
  -ffunction-sections -fdata-sections   # lets --gc-sections drop unused members
  -Wall -Wextra -Wshadow -Wconversion -Wdouble-promotion -Werror)
target_compile_definitions(rov_core_m7 PRIVATE
  EIGEN_NO_MALLOC   # any dynamic Eigen allocation would be a bug
  EIGEN_NO_IO       # no <iostream>
  NDEBUG)           # eigen_assert -> assert -> __assert_func would pull in fprintf
# Eigen needs nothing else here: there is no SIMD on a Cortex-M (no __ARM_NEON), so it
# uses its scalar path without EIGEN_DONT_VECTORIZE (main.cpp checks EIGEN_VECTORIZE).

# Link: our start-up code instead of crt0 (-nostartfiles); no libstdc++ or libsupc++
# (-nodefaultlibs: Debian ships no libstdc++ for arm-none-eabi except in the 1.5 GB
# libstdc++-arm-none-eabi-newlib, and the image must not need one), only newlib-nano's libc
# and libm, libgcc, and libnosys (stubs, linked only if something asks for a syscall).
target_link_options(rov_core_m7 PRIVATE
  -T${ROV_M7_LINKER_SCRIPT} -nostartfiles -nodefaultlibs
  -Wl,--gc-sections -Wl,-Map=$<TARGET_FILE_DIR:rov_core_m7>/rov_core_m7.map -Wl,--cref
  -Wl,--print-memory-usage)
target_link_libraries(rov_core_m7 PRIVATE -Wl,--start-group c m gcc nosys -Wl,--end-group)
set_property(TARGET rov_core_m7 APPEND PROPERTY LINK_DEPENDS ${ROV_M7_LINKER_SCRIPT})

# No heap, no exceptions, no stdio in the image; then its size. A stamp file, so that a
# failed check fails every following build too (until the image changes and passes).
set(ROV_M7_CHECK_STAMP ${CMAKE_CURRENT_BINARY_DIR}/rov_core_m7.checked)
add_custom_command(
  OUTPUT ${ROV_M7_CHECK_STAMP}
  COMMAND ${CMAKE_COMMAND} -DNM=${CMAKE_NM} -DSIZE=${ROV_ARM_SIZE} -DELF=$<TARGET_FILE:rov_core_m7>
          -DSTAMP=${ROV_M7_CHECK_STAMP} -P ${CMAKE_CURRENT_SOURCE_DIR}/check_image.cmake
  DEPENDS rov_core_m7 ${CMAKE_CURRENT_SOURCE_DIR}/check_image.cmake
  COMMENT "Checking rov_core_m7.elf for heap, exceptions and stdio; flash and RAM use"
  VERBATIM)
add_custom_target(rov_core_m7_check ALL DEPENDS ${ROV_M7_CHECK_STAMP})
