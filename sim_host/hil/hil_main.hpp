// Entry point of `rov_sim hil` (called by sim_host/src/main.cpp).
#pragma once

namespace rov::sim::hil {

/// argv[1] is "hil". default_vehicle: the vehicle file used without --scenario.
int hil_main(int argc, char** argv, const char* default_vehicle);

}  // namespace rov::sim::hil
