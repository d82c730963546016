# MAVLink 2: the C library generated at build time by mavgen from the pinned pymavlink
# (tests/install_deps.sh installs it into the build host's venv), and the pure protocol code
# of the operator link (rov_mavlink). Generation always runs on the build host, so native and
# cross builds (aarch64, armhf) get the same headers.
#
# Dialect: ardupilotmega. It includes common.xml (HEARTBEAT, SYS_STATUS, ATTITUDE, VFR_HUD,
# SERVO_OUTPUT_RAW, MANUAL_CONTROL, COMMAND_LONG, PARAM_*, STATUSTEXT, NAMED_VALUE_FLOAT) and
# adds ESC_TELEMETRY_1_TO_4 / 5_TO_8, which QGroundControl decodes for ArduPilot vehicles;
# common.xml alone has only ESC_STATUS/ESC_INFO, which QGroundControl's ArduSub screens do not use.
set(ROV_PYMAVLINK_VERSION 2.4.49)
set(_rov_venv_python "$ENV{HOME}/.cache/rov-venv/bin/python")
if(DEFINED ENV{ROV_VENV})
  set(_rov_venv_python "$ENV{ROV_VENV}/bin/python")
elseif(DEFINED ENV{XDG_CACHE_HOME})
  set(_rov_venv_python "$ENV{XDG_CACHE_HOME}/rov-venv/bin/python")
endif()
set(ROV_MAVGEN_PYTHON "${_rov_venv_python}" CACHE FILEPATH
  "Build-host Python with pymavlink ${ROV_PYMAVLINK_VERSION} (tests/install_deps.sh makes it)")
execute_process(
  COMMAND ${ROV_MAVGEN_PYTHON} -c "import os, pymavlink; from importlib.metadata import version; print(version('pymavlink')); print(os.path.dirname(pymavlink.__file__))"
  OUTPUT_VARIABLE _rov_pymavlink RESULT_VARIABLE _rov_pymavlink_rc ERROR_QUIET OUTPUT_STRIP_TRAILING_WHITESPACE)
if(NOT _rov_pymavlink_rc EQUAL 0)
  message(FATAL_ERROR "MAVLink: no pymavlink for ${ROV_MAVGEN_PYTHON}; run tests/install_deps.sh "
    "(or set ROV_MAVGEN_PYTHON to a Python with pymavlink==${ROV_PYMAVLINK_VERSION})")
endif()
string(REPLACE "\n" ";" _rov_pymavlink "${_rov_pymavlink}")
list(GET _rov_pymavlink 0 _rov_pymavlink_version)
list(GET _rov_pymavlink 1 _rov_pymavlink_dir)
if(NOT _rov_pymavlink_version VERSION_EQUAL ROV_PYMAVLINK_VERSION)
  message(FATAL_ERROR "MAVLink: ${ROV_MAVGEN_PYTHON} has pymavlink ${_rov_pymavlink_version}, "
    "the build is pinned to ${ROV_PYMAVLINK_VERSION}; run tests/install_deps.sh")
endif()
set(_rov_mavlink_xml ${_rov_pymavlink_dir}/dialects/v20/ardupilotmega.xml)
set(ROV_MAVLINK_INCLUDE ${CMAKE_CURRENT_BINARY_DIR}/generated)
set(_rov_mavlink_stamp ${ROV_MAVLINK_INCLUDE}/ardupilotmega/mavlink.h)
file(GLOB _rov_mavlink_deps ${_rov_pymavlink_dir}/dialects/v20/*.xml)
add_custom_command(
  OUTPUT ${_rov_mavlink_stamp}
  COMMAND ${CMAKE_COMMAND} -E rm -rf ${ROV_MAVLINK_INCLUDE}
  COMMAND ${ROV_MAVGEN_PYTHON} -c "import sys; from pymavlink.generator import mavgen; from argparse import Namespace; a = Namespace(output=sys.argv[1], language='C', wire_protocol='2.0', validate=False, strict_units=False, error_limit=200); sys.exit(0 if mavgen.mavgen(a, [sys.argv[2]]) else 1)" ${ROV_MAVLINK_INCLUDE} ${_rov_mavlink_xml}
  DEPENDS ${_rov_mavlink_deps}
  COMMENT "mavgen (pymavlink ${ROV_PYMAVLINK_VERSION}): MAVLink 2 C headers, dialect ardupilotmega"
  VERBATIM)
add_custom_target(rov_mavlink_generate DEPENDS ${_rov_mavlink_stamp})
message(STATUS "MAVLink: pymavlink ${_rov_pymavlink_version} (${ROV_MAVGEN_PYTHON}), dialect ardupilotmega")

# The generated C library: headers only. SYSTEM, so our warning flags do not apply to it.
add_library(rov_mavlink_c INTERFACE)
add_dependencies(rov_mavlink_c rov_mavlink_generate)
target_include_directories(rov_mavlink_c SYSTEM INTERFACE ${ROV_MAVLINK_INCLUDE} ${ROV_MAVLINK_INCLUDE}/ardupilotmega)
# ... and our one wrapper that includes it (rov/mavlink/mavlink_c.hpp: the pragmas that keep
# GCC's post-inlining warnings about the generated code out of our -Werror builds).
target_include_directories(rov_mavlink_c INTERFACE ${CMAKE_CURRENT_SOURCE_DIR}/include)
# The generated accessors read multi-byte fields straight out of the packed payload by a cast
# pointer when MAVLINK_ALIGNED_FIELDS is 1 (its default): an unaligned load, undefined
# behaviour that UBSan reports and that can fault on Arm targets. 0 makes every accessor copy
# byte by byte (protocol.h byte_copy_N).
target_compile_definitions(rov_mavlink_c INTERFACE MAVLINK_ALIGNED_FIELDS=0)

if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/src)
  file(GLOB _rov_mavlink_src CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/src/*.cpp)
  add_library(rov_mavlink STATIC ${_rov_mavlink_src})
  add_dependencies(rov_mavlink rov_mavlink_generate)
  target_include_directories(rov_mavlink PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
  target_compile_features(rov_mavlink PUBLIC cxx_std_17)
  target_link_libraries(rov_mavlink PUBLIC rov_mavlink_c PRIVATE rov_warnings)
endif()
