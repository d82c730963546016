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

add_subdirectory(unit)
add_subdirectory(sitl)
if(ROV_BUILD_BENCHMARKS)
  add_subdirectory(bench)
endif()
