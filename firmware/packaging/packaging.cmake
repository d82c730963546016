# The Debian package rov-firmware (CPack DEB), included from firmware/CMakeLists.txt.
#   cmake --build <dir> --target rov_firmware_package      -> <dir>/packages/rov-firmware_*.deb
# which builds rov_firmware alone and runs cpack. Architecture: the toolchain's
# (arm64 with toolchains/aarch64-linux-gnu.cmake, armhf with arm-linux-gnueabihf.cmake, amd64
# natively). Only the install component "rov-firmware" goes into the package:
#   /usr/bin/rov_firmware
#   /etc/rov-firmware/rov_firmware.toml                      conffile: firmware/rov_firmware.toml
#                                                            with the installed vehicle file
#   /usr/share/rov-firmware/vehicles/<vehicle>.toml          the vehicle file it names
#   /lib/systemd/system/rov-firmware.service                 Type=notify, watchdog, user rov
#   /usr/lib/sysusers.d/rov-firmware.conf                    user rov (group dialout)
#   /etc/logrotate.d/rov-firmware                            conffile: rov-firmware.logrotate,
#                                                            daily telemetry log rotation, SIGHUP
# Checked by tests/package/test_package.sh.

set(ROV_PKG_NAME rov-firmware)
set(ROV_PKG_COMPONENT rov-firmware)
set(ROV_PKG_ETC /etc/${ROV_PKG_NAME})
set(ROV_PKG_SHARE /usr/share/${ROV_PKG_NAME})
set(ROV_PKG_UNIT_DIR /lib/systemd/system)  # Debian 12 (dh_installsystemd's directory)
set(ROV_PKG_SYSUSERS_DIR /usr/lib/sysusers.d)
set(ROV_PKG_LOGROTATE_DIR /etc/logrotate.d)

# The installed configuration: the documented example with its vehicle path pointing at the
# installed vehicle file (the example's is relative to the source tree). Nothing else differs.
set(_src_cfg ${PROJECT_SOURCE_DIR}/firmware/rov_firmware.toml)
set_property(DIRECTORY APPEND PROPERTY CMAKE_CONFIGURE_DEPENDS ${_src_cfg})
file(READ ${_src_cfg} _cfg)
if(NOT _cfg MATCHES "\nvehicle = \"([^\"]+)\"")
  message(FATAL_ERROR "${_src_cfg}: no 'vehicle = \"...\"' line in [firmware]")
endif()
set(_vehicle_src ${CMAKE_MATCH_1})
if(NOT IS_ABSOLUTE ${_vehicle_src})
  set(_vehicle_src ${PROJECT_SOURCE_DIR}/firmware/${_vehicle_src})
endif()
cmake_path(NORMAL_PATH _vehicle_src)
if(NOT EXISTS ${_vehicle_src})
  message(FATAL_ERROR "${_src_cfg}: vehicle file ${_vehicle_src} not found")
endif()
cmake_path(GET _vehicle_src FILENAME _vehicle_name)
set(ROV_PKG_VEHICLE ${ROV_PKG_SHARE}/vehicles/${_vehicle_name})
string(REGEX REPLACE "\nvehicle = \"[^\"]+\"[^\n]*"
       "\nvehicle = \"${ROV_PKG_VEHICLE}\"   # installed by the rov-firmware package" _pkg_cfg "${_cfg}")
set(_pkg_dir ${CMAKE_CURRENT_BINARY_DIR}/packaging)
file(MAKE_DIRECTORY ${_pkg_dir})
# file(GENERATE) rewrites only on change; the example has no generator expressions.
file(GENERATE OUTPUT ${_pkg_dir}/rov_firmware.toml CONTENT "${_pkg_cfg}")
# Files under /etc are conffiles (dpkg keeps local edits on upgrade, asks on conflicts).
file(GENERATE OUTPUT ${_pkg_dir}/conffiles
     CONTENT "${ROV_PKG_ETC}/rov_firmware.toml\n${ROV_PKG_LOGROTATE_DIR}/${ROV_PKG_NAME}\n")

install(TARGETS rov_firmware RUNTIME DESTINATION bin COMPONENT ${ROV_PKG_COMPONENT})
install(FILES ${_pkg_dir}/rov_firmware.toml DESTINATION ${ROV_PKG_ETC} COMPONENT ${ROV_PKG_COMPONENT})
install(FILES ${_vehicle_src} DESTINATION ${ROV_PKG_SHARE}/vehicles COMPONENT ${ROV_PKG_COMPONENT})
install(FILES ${CMAKE_CURRENT_LIST_DIR}/rov-firmware.service DESTINATION ${ROV_PKG_UNIT_DIR}
        COMPONENT ${ROV_PKG_COMPONENT})
install(FILES ${CMAKE_CURRENT_LIST_DIR}/rov-firmware.sysusers DESTINATION ${ROV_PKG_SYSUSERS_DIR}
        RENAME ${ROV_PKG_NAME}.conf COMPONENT ${ROV_PKG_COMPONENT})
install(FILES ${CMAKE_CURRENT_LIST_DIR}/rov-firmware.logrotate DESTINATION ${ROV_PKG_LOGROTATE_DIR}
        RENAME ${ROV_PKG_NAME} COMPONENT ${ROV_PKG_COMPONENT})

# Debian architecture of the binary: from the compiler's multiarch triple (the cross
# toolchains set it; Debian's native g++ reports it too), else dpkg-architecture.
set(_triple ${CMAKE_CXX_LIBRARY_ARCHITECTURE})
if(NOT _triple)
  set(_triple ${CMAKE_LIBRARY_ARCHITECTURE})
endif()
set(_deb_arch_aarch64-linux-gnu arm64)
set(_deb_arch_arm-linux-gnueabihf armhf)
set(_deb_arch_x86_64-linux-gnu amd64)
set(_deb_arch_i386-linux-gnu i386)
set(_deb_arch_riscv64-linux-gnu riscv64)
if(_triple AND DEFINED _deb_arch_${_triple})
  set(ROV_PKG_ARCH ${_deb_arch_${_triple}})
else()
  find_program(ROV_DPKG_ARCHITECTURE dpkg-architecture)
  if(ROV_DPKG_ARCHITECTURE AND _triple)
    execute_process(COMMAND ${ROV_DPKG_ARCHITECTURE} -qDEB_HOST_ARCH -t ${_triple}
                    OUTPUT_VARIABLE ROV_PKG_ARCH OUTPUT_STRIP_TRAILING_WHITESPACE ERROR_QUIET)
  endif()
  if(NOT ROV_PKG_ARCH)
    message(WARNING "rov-firmware package: Debian architecture of '${_triple}' unknown; set ROV_PKG_ARCH")
    set(ROV_PKG_ARCH unknown)
  endif()
endif()
set(ROV_PKG_ARCH ${ROV_PKG_ARCH} CACHE STRING "Debian architecture of the rov-firmware package")

set(CPACK_GENERATOR DEB)
set(CPACK_PACKAGE_NAME ${ROV_PKG_NAME})
set(CPACK_PACKAGE_VERSION ${PROJECT_VERSION})  # refined at cpack time, see cpack_project_config
set(CPACK_PACKAGE_VENDOR "ROV control firmware project")
set(CPACK_PACKAGE_DESCRIPTION_SUMMARY "ROV control firmware: adaptive controller, DroneCAN thrusters, Seatex MRU")
# Debian's long description, after the summary line: lines of at most 80 columns (cpack
# indents them, and writes the empty line as " .").
string(JOIN "\n" CPACK_DEBIAN_PACKAGE_DESCRIPTION
  "rov_firmware runs the control loop on the vehicle's control computer: the direct"
  "model reference adaptive controller with reference model decomposition and"
  "adjustment, DroneCAN esc.RawCommand to the thrusters over SocketCAN, a Kongsberg"
  "Seatex MRU on a serial port, failsafes, an operator command socket and a"
  "telemetry log."
  ""
  "The systemd service rov-firmware runs it as user rov with CAP_SYS_NICE and"
  "CAP_IPC_LOCK only, and a watchdog fed by the control loop. The package neither"
  "enables nor starts it.")
set(CPACK_PACKAGING_INSTALL_PREFIX /usr)
set(CPACK_INSTALL_CMAKE_PROJECTS "${CMAKE_BINARY_DIR};${PROJECT_NAME};${ROV_PKG_COMPONENT};/")
set(CPACK_STRIP_FILES ON)
set(CPACK_DEBIAN_FILE_NAME DEB-DEFAULT)
set(CPACK_DEBIAN_PACKAGE_RELEASE 1)
set(CPACK_DEBIAN_PACKAGE_ARCHITECTURE ${ROV_PKG_ARCH})
set(ROV_PACKAGE_MAINTAINER "ROV control firmware maintainers <rov-firmware@localhost>"
    CACHE STRING "Maintainer field of the rov-firmware package")
set(CPACK_DEBIAN_PACKAGE_MAINTAINER ${ROV_PACKAGE_MAINTAINER})
set(CPACK_DEBIAN_PACKAGE_SECTION misc)
set(CPACK_DEBIAN_PACKAGE_PRIORITY optional)
# Written by hand, not by dpkg-shlibdeps: a cross build has no libc6:<arch> whose symbols
# file dpkg-shlibdeps needs (the cross libc is libc6-<arch>-cross). The binary needs
# libc.so.6, libm.so.6 (libc6), libstdc++.so.6 and libgcc_s.so.1 of the GCC 12 / glibc 2.36
# toolchain of Debian 12; the highest symbol versions it references are GLIBC_2.34,
# GLIBCXX_3.4.29 (libstdc++6 of GCC 12 has up to 3.4.30) and GCC_3.0, on armhf GCC_3.5 (the
# ARM EHABI unwinder; libgcc-s1's symbols file maps it to 3.5).
# tests/package/test_package.sh reads NEEDED and the symbol versions from the packaged
# binary and fails when these bounds no longer cover them.
if(ROV_PKG_ARCH STREQUAL "armhf")
  set(_libgcc_min 3.5)
else()
  set(_libgcc_min 3.0)
endif()
set(CPACK_DEBIAN_PACKAGE_DEPENDS "libc6 (>= 2.34), libgcc-s1 (>= ${_libgcc_min}), libstdc++6 (>= 12), adduser")
set(CPACK_DEBIAN_PACKAGE_SUGGESTS "can-utils")
set(CPACK_DEBIAN_PACKAGE_SHLIBDEPS OFF)
set(CPACK_DEBIAN_PACKAGE_CONTROL_EXTRA
    ${CMAKE_CURRENT_LIST_DIR}/postinst ${CMAKE_CURRENT_LIST_DIR}/prerm ${CMAKE_CURRENT_LIST_DIR}/postrm
    ${_pkg_dir}/conffiles)
set(CPACK_DEBIAN_PACKAGE_CONTROL_STRICT_PERMISSION ON)  # scripts 0755, conffiles 0644
# The package version names the commit the binary was built from, read at cpack time from
# the facts firmware/cmake/git_version.cmake wrote at the last build.
configure_file(${CMAKE_CURRENT_LIST_DIR}/cpack_project_config.cmake.in ${_pkg_dir}/cpack_project_config.cmake @ONLY)
set(CPACK_PROJECT_CONFIG_FILE ${_pkg_dir}/cpack_project_config.cmake)
include(CPack)

# cpack first builds the `preinstall` target, which by default depends on `all`: the whole
# tree (simulator, sitl tests, benchmarks) just to package one binary. Without that
# dependency, rov_firmware_package builds what the package holds, then runs cpack.
# (`make install` and `make package` then expect rov_firmware built; the cache variable is
# read in the top directory, where a normal variable set here would not be seen.)
set(CMAKE_SKIP_INSTALL_ALL_DEPENDENCY ON CACHE BOOL "install/preinstall do not build the whole tree first")
add_custom_target(rov_firmware_package
  COMMAND ${CMAKE_COMMAND} -E rm -rf ${CMAKE_BINARY_DIR}/packages
  COMMAND ${CMAKE_CPACK_COMMAND} --config ${CMAKE_BINARY_DIR}/CPackConfig.cmake -B ${CMAKE_BINARY_DIR}/packages
  COMMENT "Packaging rov-firmware (${ROV_PKG_ARCH}) into ${CMAKE_BINARY_DIR}/packages" VERBATIM)
add_dependencies(rov_firmware_package rov_firmware)
