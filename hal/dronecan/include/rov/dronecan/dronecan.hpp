// Umbrella header of the DroneCAN (UAVCAN v0) codec: pure, allocation-free, exception-free.
// See hal/dronecan/PROTOCOL.md for the wire format this implements.
#pragma once

#include "rov/dronecan/bits.hpp"
#include "rov/dronecan/can.hpp"
#include "rov/dronecan/messages.hpp"
#include "rov/dronecan/receiver.hpp"
#include "rov/dronecan/transfer.hpp"
