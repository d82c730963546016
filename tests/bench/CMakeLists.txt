# Google Benchmark programs (not tests: run them by hand, see README "Performance").
# benchmark::benchmark comes from tests/CMakeLists.txt (this directory is added only when found).
add_executable(bench_controller bench_controller.cpp)
target_link_libraries(bench_controller PRIVATE benchmark::benchmark rov_sim_lib rov_warnings)
target_compile_definitions(bench_controller PRIVATE ROV_SCENARIO_DIR="${PROJECT_SOURCE_DIR}/sim_host/scenarios")

add_executable(bench_loop bench_loop.cpp)
target_link_libraries(bench_loop PRIVATE benchmark::benchmark rov_firmware_lib rov_warnings)

if(TARGET rov_mavlink)
  add_executable(bench_link bench_link.cpp)
  target_include_directories(bench_link PRIVATE ${PROJECT_SOURCE_DIR}/tests/unit/mavlink)
  target_link_libraries(bench_link PRIVATE benchmark::benchmark rov_firmware_lib rov_warnings)
endif()

# The firmware's sample -> frames path per cycle without the kernel (sample_path.hpp, shared with
# tests/unit/firmware/test_sample_path_alloc.cpp): MRU parse + pairing, controller step + allocation,
# DroneCAN RawCommand frames, per stage and whole.
if(TARGET rov_hal_linux_can AND TARGET rov_mru)
  add_executable(bench_sample_path bench_sample_path.cpp)
  target_link_libraries(bench_sample_path PRIVATE benchmark::benchmark rov_firmware_lib rov_mru rov_hal_linux_can rov_hal_linux_serial
                                                  rov_warnings)
  target_compile_definitions(bench_sample_path PRIVATE ROV_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
endif()
