# libFuzzer harnesses (Clang only). Each target below is a self-contained block.

# ---- fuzz_dronecan: DroneCAN receiver and decoders (hal/dronecan). Self-contained block. ----
# Built with Clang only. The codec sources are compiled into the fuzzer itself so they carry the
# coverage instrumentation (rov_dronecan stays uninstrumented for everything else). Run e.g.
#   ./fuzz_dronecan -max_total_time=30
if(CMAKE_CXX_COMPILER_ID STREQUAL "Clang" AND TARGET rov_dronecan)
  get_target_property(_dronecan_dir rov_dronecan SOURCE_DIR)
  get_target_property(_dronecan_rel_srcs rov_dronecan SOURCES)
  set(_dronecan_srcs "")
  foreach(_src IN LISTS _dronecan_rel_srcs)
    if(IS_ABSOLUTE "${_src}")
      list(APPEND _dronecan_srcs "${_src}")
    else()
      list(APPEND _dronecan_srcs "${_dronecan_dir}/${_src}")
    endif()
  endforeach()
  add_executable(fuzz_dronecan ${CMAKE_CURRENT_LIST_DIR}/fuzz_dronecan.cpp ${_dronecan_srcs})
  target_include_directories(fuzz_dronecan PRIVATE ${_dronecan_dir}/include)
  target_compile_options(fuzz_dronecan PRIVATE -g -fno-omit-frame-pointer -fsanitize=fuzzer,address,undefined
                                               -fno-sanitize-recover=undefined)
  target_link_options(fuzz_dronecan PRIVATE -fsanitize=fuzzer,address,undefined)
  target_link_libraries(fuzz_dronecan PRIVATE rov_warnings)
endif()

# ---- fuzz_mru: MRU telegram parsers (hal/mru), NMEA $PSXN and EM3000. Self-contained block. ----
# Built with Clang only. The parser sources are compiled into the fuzzer so they carry the coverage
# instrumentation (rov_mru itself stays uninstrumented). Run e.g.
#   ./fuzz_mru -max_total_time=30
if(CMAKE_CXX_COMPILER_ID STREQUAL "Clang" AND TARGET rov_mru)
  get_target_property(_mru_dir rov_mru SOURCE_DIR)
  get_target_property(_mru_rel_srcs rov_mru SOURCES)
  set(_mru_srcs "")
  foreach(_src IN LISTS _mru_rel_srcs)
    if(IS_ABSOLUTE "${_src}")
      list(APPEND _mru_srcs "${_src}")
    else()
      list(APPEND _mru_srcs "${_mru_dir}/${_src}")
    endif()
  endforeach()
  add_executable(fuzz_mru ${CMAKE_CURRENT_LIST_DIR}/fuzz_mru.cpp ${_mru_srcs})
  target_include_directories(fuzz_mru PRIVATE ${_mru_dir}/include ${_mru_dir}/src)
  target_compile_options(fuzz_mru PRIVATE -g -fno-omit-frame-pointer -fsanitize=fuzzer,address,undefined
                                          -fno-sanitize-recover=undefined)
  target_link_options(fuzz_mru PRIVATE -fsanitize=fuzzer,address,undefined)
  target_link_libraries(fuzz_mru PRIVATE rov_warnings)
endif()
