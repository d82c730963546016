# rov_firmware (target binary) arrives with the firmware issue: Linux SocketCAN and
# serial HAL backend, real-time loop. Nothing is built here yet.
