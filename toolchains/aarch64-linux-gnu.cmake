# 64-bit Arm Linux (e.g. Raspberry Pi 4/5, Jetson, i.MX8 control computers) with Debian's
# cross compiler: apt-get install g++-aarch64-linux-gnu qemu-user-static, and for the tests
# libgtest-dev:arm64 (after dpkg --add-architecture arm64); tests/cross/install_cross_deps.sh
# does all of it.
#   cmake --preset aarch64 && cmake --build --preset aarch64 && ctest --preset aarch64-unit
set(ROV_CROSS_TRIPLE aarch64-linux-gnu)
set(ROV_CROSS_PROCESSOR aarch64)
set(ROV_CROSS_QEMU qemu-aarch64-static)
include(${CMAKE_CURRENT_LIST_DIR}/debian-cross-linux.cmake)
