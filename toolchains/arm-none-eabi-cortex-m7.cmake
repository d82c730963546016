# Bare-metal Cortex-M7 (STM32F7/H7 class) with Debian's Arm embedded toolchain:
# apt-get install gcc-arm-none-eabi libnewlib-arm-none-eabi libstdc++-arm-none-eabi-dev
# (the C++ headers; no libstdc++ library is linked, see core/baremetal/CMakeLists.txt).
# Used by the separate project core/baremetal only (the host project needs an OS):
#   cmake -S core/baremetal --preset cortex-m7 && cmake --build build-cross-cortex-m7
set(CMAKE_SYSTEM_NAME Generic)      # no OS
set(CMAKE_SYSTEM_PROCESSOR cortex-m7)
set(CMAKE_C_COMPILER arm-none-eabi-gcc)
set(CMAKE_CXX_COMPILER arm-none-eabi-g++)
set(CMAKE_ASM_COMPILER arm-none-eabi-gcc)
# CMake's compiler checks cannot link a program without a linker script: compile only.
set(CMAKE_TRY_COMPILE_TARGET_TYPE STATIC_LIBRARY)

# The ABI: Cortex-M7, Thumb-2, FPv5 double-precision FPU with 16 D registers, hard-float
# calling convention. Also on the link line, where it selects newlib's thumb/v7e-m+dp/hard
# multilib (arm-none-eabi-gcc <flags> -print-multi-directory).
set(ROV_M7_ARCH_FLAGS "-mcpu=cortex-m7 -mthumb -mfpu=fpv5-d16 -mfloat-abi=hard")
set(CMAKE_C_FLAGS_INIT "${ROV_M7_ARCH_FLAGS}")
set(CMAKE_CXX_FLAGS_INIT "${ROV_M7_ARCH_FLAGS}")
set(CMAKE_ASM_FLAGS_INIT "${ROV_M7_ARCH_FLAGS}")
# newlib-nano, and libnosys's stubs instead of semihosting or an OS.
set(CMAKE_EXE_LINKER_FLAGS_INIT "${ROV_M7_ARCH_FLAGS} --specs=nano.specs --specs=nosys.specs")

# Target libraries and headers only from the toolchain's own tree; programs from the host.
# Packages BOTH: Eigen's arch-independent config in /usr/share/eigen3/cmake (header-only).
set(CMAKE_FIND_ROOT_PATH /usr/lib/arm-none-eabi)
set(CMAKE_FIND_ROOT_PATH_MODE_PROGRAM NEVER)
set(CMAKE_FIND_ROOT_PATH_MODE_LIBRARY ONLY)
set(CMAKE_FIND_ROOT_PATH_MODE_INCLUDE ONLY)
set(CMAKE_FIND_ROOT_PATH_MODE_PACKAGE BOTH)

# arm-none-eabi-size is not among the binutils CMake looks up itself (CMAKE_NM,
# CMAKE_OBJDUMP, ... come from the compiler's prefix).
find_program(ROV_ARM_SIZE arm-none-eabi-size REQUIRED)
