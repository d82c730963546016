// Prints the datagrams the HIL pilot (sim_host/hil/pilot.hpp) sends for a scenario file's
// [[pilot]] tables, for the independent check with pymavlink (tests/hil/pilot_pymavlink.py):
// the schedule run on a virtual clock (scenario time 0 at tick 5, until 2 s after the last
// row), one line per datagram:
//   DGRAM <tick> <scenario time> <hex bytes>
//   hil_pilot_dump SCENARIO.toml
#include <cstdio>
#include <string>

#include "pilot.hpp"

int main(int argc, char** argv) {
  if (argc != 2) {
    std::fprintf(stderr, "usage: hil_pilot_dump SCENARIO.toml\n");
    return 2;
  }
  rov::sim::hil::PilotSpec spec;
  std::string err;
  if (!rov::sim::hil::load_pilot_spec(argv[1], spec, err)) {
    std::fprintf(stderr, "%s\n", err.c_str());
    return 1;
  }
  const double end = (spec.rows.empty() ? 0.0 : spec.rows.back().t_s) + 2.0;
  rov::sim::hil::PilotSchedule sched(spec);
  rov::sim::hil::PilotEncoder enc;
  rov::sim::hil::PilotDatagram out[rov::sim::hil::PilotSchedule::kMaxPerTick];
  constexpr std::int64_t kT0Tick = 5;
  for (std::int64_t k = 0;; ++k) {
    const double t = k < kT0Tick ? -1.0 : static_cast<double>(k - kT0Tick) * 0.04;
    if (t > end) break;
    const std::size_t n = sched.tick(k, t, out, rov::sim::hil::PilotSchedule::kMaxPerTick);
    for (std::size_t i = 0; i < n; ++i) {
      std::uint8_t buf[300];
      const std::size_t len = enc.encode(out[i], buf, sizeof buf);
      if (len == 0) return 1;
      std::printf("DGRAM %lld %.6f ", static_cast<long long>(k), t);
      for (std::size_t b = 0; b < len; ++b) std::printf("%02x", buf[b]);
      std::printf("\n");
    }
  }
  return 0;
}
