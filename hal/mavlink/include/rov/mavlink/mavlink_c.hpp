// The generated MAVLink 2 C library (dialect ardupilotmega, hal/mavlink/CMakeLists.txt), the
// one place it is included from. It comes in as a SYSTEM header: our warning flags do not
// apply to it.
#pragma once

#include <ardupilotmega/mavlink.h>
