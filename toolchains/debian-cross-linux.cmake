# Shared part of the Debian cross toolchains for Linux targets (included by
# aarch64-linux-gnu.cmake and arm-linux-gnueabihf.cmake, which set ROV_CROSS_TRIPLE,
# ROV_CROSS_PROCESSOR and ROV_CROSS_QEMU first).
#
# Debian's cross compilers (g++-<triple>) are built for a multiarch layout, not for a
# separate sysroot: they look in /usr/<triple>/{include,lib} (libc6-dev-<arch>-cross,
# libstdc++-12-dev-<arch>-cross), then /usr/lib/<triple> (packages installed with
# `dpkg --add-architecture`, e.g. libgtest-dev:arm64), then /usr/include (arch-independent
# headers such as toml++ and gtest). So no CMAKE_SYSROOT/--sysroot here: it would break
# exactly those paths (`<triple>-g++ -print-sysroot` is empty).

set(CMAKE_SYSTEM_NAME Linux)
set(CMAKE_SYSTEM_PROCESSOR ${ROV_CROSS_PROCESSOR})
set(CMAKE_C_COMPILER ${ROV_CROSS_TRIPLE}-gcc)
set(CMAKE_CXX_COMPILER ${ROV_CROSS_TRIPLE}-g++)
# Makes find_package search /usr/lib/<triple>/cmake (multiarch) and never the host's
# /usr/lib/x86_64-linux-gnu.
set(CMAKE_LIBRARY_ARCHITECTURE ${ROV_CROSS_TRIPLE})

# The target's C/C++ runtime lives in /usr/<triple>.
set(CMAKE_FIND_ROOT_PATH /usr/${ROV_CROSS_TRIPLE})
# Programs (python, qemu, cmake itself) are the build machine's.
set(CMAKE_FIND_ROOT_PATH_MODE_PROGRAM NEVER)
# Libraries: the target's only, so a host library can never be linked by mistake.
set(CMAKE_FIND_ROOT_PATH_MODE_LIBRARY ONLY)
# Headers and package configs: the target root first, then the host prefixes. This is
# what lets arch-independent packages resolve: Eigen3Config.cmake in /usr/share/eigen3/cmake
# (header-only, /usr/include/eigen3), and GTestConfig.cmake of libgtest-dev:<arch> in
# /usr/lib/<triple>/cmake/GTest (found through CMAKE_LIBRARY_ARCHITECTURE above; the host's
# amd64 copy in /usr/lib/x86_64-linux-gnu is not on that path).
set(CMAKE_FIND_ROOT_PATH_MODE_INCLUDE BOTH)
set(CMAKE_FIND_ROOT_PATH_MODE_PACKAGE BOTH)

# toml++: Debian's libtomlplusplus-dev installs its CMake config only for the host arch
# (/usr/lib/x86_64-linux-gnu/cmake, an imported target of the amd64 .so), and installing
# libtomlplusplus-dev:<arch> would pull libc6:<arch>, which must match the host libc6
# version exactly (apt wants to upgrade the host's glibc for it). The project uses toml++
# header-only (TOML_HEADER_ONLY=1, hal/config), so a header-only stand-in config suffices.
if(NOT tomlplusplus_DIR)
  set(tomlplusplus_DIR ${CMAKE_CURRENT_LIST_DIR}/cmake/tomlplusplus CACHE PATH
      "toml++ header-only config for cross builds (toolchains/cmake/tomlplusplus)")
endif()

# Run target binaries (ctest, and gtest_discover_tests at build time) under qemu user-mode
# emulation (qemu-user-static); -L points qemu at the target's dynamic loader and libc.
find_program(ROV_CROSS_QEMU_PATH ${ROV_CROSS_QEMU} REQUIRED)
set(CMAKE_CROSSCOMPILING_EMULATOR ${ROV_CROSS_QEMU_PATH} -L /usr/${ROV_CROSS_TRIPLE})
