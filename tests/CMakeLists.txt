# Test tiers (ctest labels): unit (core, parsers), sitl (closed-loop scenarios),
# vcan (real SocketCAN), hil (firmware binary against the simulator).
#
# GoogleTest and Google Benchmark are optional: without them for the target (e.g. a cross
# configure with no libgtest-dev:<arch> / libbenchmark-dev:<arch>) the tests or the
# benchmarks switch off with one status line and the rest of the project configures.
find_package(GTest QUIET)
if(NOT GTest_FOUND)
  message(STATUS "Tests off: no GoogleTest for ${CMAKE_SYSTEM_PROCESSOR} (libgtest-dev for the target)")
  return()
endif()
include(GoogleTest)
if(ROV_BUILD_BENCHMARKS)
  find_package(benchmark QUIET)  # benchmark::benchmark, seen by tests/bench and tests/unit
  if(NOT benchmark_FOUND)
    message(STATUS "Benchmarks off: no Google Benchmark for ${CMAKE_SYSTEM_PROCESSOR} (libbenchmark-dev for the target)")
    set(ROV_BUILD_BENCHMARKS OFF)  # this directory and its subdirectories
  endif()
endif()

# rov_add_gtest(<name> LABEL <label> SOURCES <src...> [LIBS <lib...>])
# Each executable also joins the target rov_tests_<label>, which builds only that tier's
# tests (tests/cross/run_cross.sh: `--target rov_tests_unit`). A test of that label made with
# add_test() that runs another executable must add it too:
#   add_dependencies(rov_tests_unit <executable>)
function(rov_add_gtest name)
  cmake_parse_arguments(T "" "LABEL" "SOURCES;LIBS" ${ARGN})
  add_executable(${name} ${T_SOURCES})
  target_link_libraries(${name} PRIVATE GTest::gtest GTest::gtest_main rov_warnings ${T_LIBS})
  gtest_discover_tests(${name} PROPERTIES LABELS ${T_LABEL} DISCOVERY_TIMEOUT 60)
  if(NOT TARGET rov_tests_${T_LABEL})
    add_custom_target(rov_tests_${T_LABEL})
  endif()
  add_dependencies(rov_tests_${T_LABEL} ${name})
endfunction()

# Python for the independent-implementation checks (dronecan from PyPI, pynmea2 and
# python-can from Debian). tests/install_deps.sh makes a venv that sees both.
if(DEFINED ENV{ROV_TEST_PYTHON})
  set(_rov_py_default $ENV{ROV_TEST_PYTHON})
else()
  set(_rov_py_default /usr/bin/python3)
endif()
set(ROV_TEST_PYTHON ${_rov_py_default} CACHE FILEPATH "Python with dronecan, pynmea2 and python-can for the tests")

add_subdirectory(unit)
add_subdirectory(sitl)
add_subdirectory(fuzz)  # libFuzzer harnesses, built only with clang
if(ROV_BUILD_BENCHMARKS)
  add_subdirectory(bench)
endif()
add_subdirectory(vcan)
add_subdirectory(hil)  # host-in-the-loop: unit tests and rov_firmware flying rov_sim hil (tests/hil)
add_subdirectory(systemd)  # the installed package under systemd as PID 1 (label systemd, one VM boot)
if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/mavlink/CMakeLists.txt)
  add_subdirectory(mavlink)  # ground stations (pymavlink, MAVProxy) against rov_firmware (label vcan_inner)
endif()
