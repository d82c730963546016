# The controller core: Eigen and the freestanding parts of the standard library only.
# rov_core is header-only templates; rov_core_instances compiles the instantiations we
# ship with -fno-exceptions -fno-rtti, and a check fails the build when a forbidden
# header or construct (OS, I/O, threads, heap, exceptions) appears in core/.

file(GLOB_RECURSE ROV_CORE_SOURCES CONFIGURE_DEPENDS
  ${CMAKE_CURRENT_SOURCE_DIR}/include/*.hpp ${CMAKE_CURRENT_SOURCE_DIR}/src/*.cpp)

set(ROV_CORE_CHECK_STAMP ${CMAKE_CURRENT_BINARY_DIR}/core_check.stamp)
add_custom_command(
  OUTPUT ${ROV_CORE_CHECK_STAMP}
  COMMAND ${CMAKE_COMMAND} -DROOT=${CMAKE_CURRENT_SOURCE_DIR} -DSTAMP=${ROV_CORE_CHECK_STAMP}
          -P ${CMAKE_CURRENT_SOURCE_DIR}/cmake/check_core.cmake
  DEPENDS ${ROV_CORE_SOURCES} ${CMAKE_CURRENT_SOURCE_DIR}/cmake/check_core.cmake
  COMMENT "Checking core/ for OS, I/O, heap and exception use"
  VERBATIM)
add_custom_target(rov_core_check ALL DEPENDS ${ROV_CORE_CHECK_STAMP})

add_library(rov_core INTERFACE)
target_include_directories(rov_core INTERFACE ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(rov_core INTERFACE Eigen3::Eigen)
add_dependencies(rov_core rov_core_check)

add_library(rov_core_instances STATIC src/instances.cpp)
target_link_libraries(rov_core_instances PUBLIC rov_core PRIVATE rov_warnings)
target_compile_options(rov_core_instances PRIVATE -fno-exceptions -fno-rtti)
target_compile_definitions(rov_core_instances PRIVATE EIGEN_NO_MALLOC EIGEN_NO_IO)
add_dependencies(rov_core_instances rov_core_check)
