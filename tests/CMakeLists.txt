# Test tiers (ctest labels): unit (core, parsers), sitl (closed-loop scenarios),
# vcan (real SocketCAN), hil (firmware binary against the simulator).
find_package(GTest REQUIRED)
include(GoogleTest)

# rov_add_gtest(<name> LABEL <label> SOURCES <src...> [LIBS <lib...>])
function(rov_add_gtest name)
  cmake_parse_arguments(T "" "LABEL" "SOURCES;LIBS" ${ARGN})
  add_executable(${name} ${T_SOURCES})
  target_link_libraries(${name} PRIVATE GTest::gtest GTest::gtest_main rov_warnings ${T_LIBS})
  gtest_discover_tests(${name} PROPERTIES LABELS ${T_LABEL} DISCOVERY_TIMEOUT 60)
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
