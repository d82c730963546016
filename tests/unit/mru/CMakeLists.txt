# MRU telegram parsers: $PSXN (NMEA) and EM Attitude 3000, see hal/mru/PROTOCOL.md.
rov_add_gtest(test_mru LABEL unit
  SOURCES test_decimal.cpp test_psxn.cpp test_psxn_vectors.cpp test_em3000.cpp test_yaw_rate.cpp test_freeze_monitor.cpp
          test_mru_no_alloc.cpp ${PROJECT_SOURCE_DIR}/tests/support/alloc_counter.cpp
  LIBS rov_mru)
target_include_directories(test_mru PRIVATE ${CMAKE_CURRENT_SOURCE_DIR} ${PROJECT_SOURCE_DIR}/tests/support)

# The checked-in nmea_vectors.inc must be what pynmea2 produces: regenerate into the build
# tree and diff. Needs Debian's python3-nmea2, so the system interpreter is used (not a
# pyenv one earlier in PATH); skipped (exit 77) only when pynmea2 is not importable.
add_test(NAME mru_nmea_vectors_up_to_date
  COMMAND ${ROV_TEST_PYTHON} ${CMAKE_CURRENT_SOURCE_DIR}/gen_vectors.py
          --check ${CMAKE_CURRENT_SOURCE_DIR}/nmea_vectors.inc ${CMAKE_CURRENT_BINARY_DIR}/nmea_vectors.inc)
set_tests_properties(mru_nmea_vectors_up_to_date PROPERTIES LABELS unit SKIP_RETURN_CODE 77)
