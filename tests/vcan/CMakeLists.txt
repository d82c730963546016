# Real-SocketCAN tests (label vcan). with_vcan.sh runs the command directly where the
# kernel has vcan and inside a small qemu VM elsewhere (prepare it once with
# tests/vcan/prepare_vm.sh, as root). See the top of with_vcan.sh for running many
# tests (label vcan_inner) inside one VM boot.
set(ROV_WITH_VCAN ${CMAKE_CURRENT_SOURCE_DIR}/with_vcan.sh)
# Inside the VM /tmp is a fresh tmpfs: share the source and build trees explicitly, so a
# checkout under /tmp (as CI's may be) is visible there too.
set(ROV_VCAN_ENV "VCAN_RW_DIRS=${PROJECT_SOURCE_DIR}:${CMAKE_BINARY_DIR}")

add_test(NAME vcan_smoke
         COMMAND ${ROV_WITH_VCAN} --auto -- ${CMAKE_CURRENT_SOURCE_DIR}/smoke_test.sh
         WORKING_DIRECTORY ${CMAKE_CURRENT_BINARY_DIR})
set_tests_properties(vcan_smoke PROPERTIES
  LABELS vcan
  RESOURCE_LOCK vcan_vm
  ENVIRONMENT "${ROV_VCAN_ENV}"
  TIMEOUT 600)   # the VM itself is killed after VCAN_VM_TIMEOUT (default 300 s)
if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/can/CMakeLists.txt)
  add_subdirectory(can)  # SocketCAN thruster bus tests (one VM boot for all of them)
endif()
add_subdirectory(firmware)  # rov_firmware on vcan0 (its test joins the vcan_inner set)
