# 32-bit Arm Linux, hard-float ABI (ARMv7-A with VFPv3-D16, Debian's armhf baseline; e.g.
# BeagleBone, older Raspberry Pi OS) with Debian's cross compiler: apt-get install
# g++-arm-linux-gnueabihf qemu-user-static, and for the tests libgtest-dev:armhf (after
# dpkg --add-architecture armhf); tests/cross/install_cross_deps.sh --armhf does it.
#   cmake --preset armhf && cmake --build --preset armhf && ctest --preset armhf-unit
set(ROV_CROSS_TRIPLE arm-linux-gnueabihf)
set(ROV_CROSS_PROCESSOR armv7l)
set(ROV_CROSS_QEMU qemu-arm-static)
include(${CMAKE_CURRENT_LIST_DIR}/debian-cross-linux.cmake)
