# Closed-loop scenarios on the simulated plant (ctest label sitl).
rov_add_gtest(test_paper_cases LABEL sitl SOURCES test_paper_cases.cpp LIBS rov_sim_lib)
target_include_directories(test_paper_cases PRIVATE ${PROJECT_SOURCE_DIR}/tests/support)
# gtest_main is linked by rov_add_gtest; this binary has its own main() (FPE traps), which
# takes precedence over the one in the gtest_main archive.

add_test(NAME rov_sim_cli COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/test_rov_sim_cli.sh $<TARGET_FILE:rov_sim> --with-plot)
set_tests_properties(rov_sim_cli PROPERTIES LABELS sitl TIMEOUT 300)
add_dependencies(rov_tests_sitl rov_sim)

rov_add_gtest(test_scenarios LABEL sitl SOURCES test_scenarios.cpp LIBS rov_sim_lib)
target_include_directories(test_scenarios PRIVATE ${PROJECT_SOURCE_DIR}/tests/support)
target_compile_definitions(test_scenarios PRIVATE ROV_SCENARIO_DIR="${PROJECT_SOURCE_DIR}/sim_host/scenarios"
                                                 ROV_SOURCE_DIR="${PROJECT_SOURCE_DIR}")

add_test(NAME rov_sim_campaign COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/test_campaign.sh $<TARGET_FILE:rov_sim> ${PROJECT_SOURCE_DIR}
                                       --with-plot)
set_tests_properties(rov_sim_campaign PROPERTIES LABELS sitl TIMEOUT 300)

# tests/hil/hil_pilot.toml's [[pilot]] rows flown by rov_firmware's application in `rov_sim
# scenario` (what tests/hil/hil_pilot.py compares the HIL flight with).
rov_add_gtest(test_pilot_scenario LABEL sitl SOURCES test_pilot_scenario.cpp LIBS rov_sim_lib)
target_include_directories(test_pilot_scenario PRIVATE ${PROJECT_SOURCE_DIR}/tests/support)
target_compile_definitions(test_pilot_scenario PRIVATE ROV_HIL_DIR="${PROJECT_SOURCE_DIR}/tests/hil")
