cmake_minimum_required(VERSION 3.22)
project(rov_control VERSION 0.1.0 LANGUAGES CXX)

set(CMAKE_CXX_STANDARD 17)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)
if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE RelWithDebInfo CACHE STRING "Build type" FORCE)
endif()

option(ROV_BUILD_TESTS "Build the test suite" ON)
option(ROV_BUILD_BENCHMARKS "Build the Google Benchmark programs" ON)
set(ROV_SANITIZE "" CACHE STRING "Sanitizers for a checking build, e.g. address,undefined")

find_package(Eigen3 3.4 REQUIRED NO_MODULE)
find_package(tomlplusplus 3 REQUIRED)  # configuration files (Debian libtomlplusplus-dev)

# Warnings as errors for our own code only (third-party headers come in as SYSTEM).
add_library(rov_warnings INTERFACE)
target_compile_options(rov_warnings INTERFACE
  -Wall -Wextra -Wshadow -Wconversion -Wdouble-promotion -Werror)

if(ROV_SANITIZE)
  add_compile_options(-fsanitize=${ROV_SANITIZE} -fno-omit-frame-pointer -fno-sanitize-recover=all)
  add_link_options(-fsanitize=${ROV_SANITIZE})
endif()

add_subdirectory(core)
add_subdirectory(hal)
add_subdirectory(sim_host)
add_subdirectory(firmware)

if(ROV_BUILD_TESTS)
  enable_testing()
  add_subdirectory(tests)
endif()
