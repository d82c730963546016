// Test driver for the SocketCAN thruster bus on a real interface (vcan0 in the tests/vcan VM).
//
//   can_bus_driver [--iface vcan0] [--node-id 10] [--seconds 3] [--rate 50]
//                  [--esc-map 0,1,2,3,4,5,6,7] [--thrust F0,F1,...] [--thrust2 T:F0,F1,...]
//                  [--thrust2-file PATH] [--health ok|warning|error] [--final-zero] [--zero-only]
//
// Opens the bus, then every 1/rate s: poll(now), write(setpoints) (thrust2 from T seconds on), and
// prints what it sees, one machine-readable line per event (key=value, t = seconds since start).
// --thrust2-file: switch to the --thrust2 setpoints once PATH exists (prints SWITCH t=).
//   READY t=0
//   ESC t= thruster= esc_index= node= rpm= voltage= current= temperature= power= error_count=
//       (one line per new esc.Status report)
//   ALIVE t= thruster= alive=0|1 prev_t=  (on every change of esc_alive; prev_t = previous cycle)
//   STATE t= controller= zero_pending=    (on every change)
//   WRITE t= status=                      (on every change of write()'s status)
//   NODE t= node= health= mode= uptime=   (first NodeStatus of another node)
//   COUNTERS key=value...                 (at the end)
// Exit 0; 77 when the interface does not exist (ctest skip); 2 when open() fails otherwise.
#include <sys/stat.h>
#include <time.h>

#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <string>

#include "rov/hal/linux_can/dronecan_thruster_bus.hpp"

namespace {

using rov::hal::Status;
using rov::hal::linux_can::DroneCanBusConfig;
using rov::hal::linux_can::DroneCanThrusterBus;

std::int64_t mono_ns() {
  timespec ts{};
  clock_gettime(CLOCK_MONOTONIC, &ts);
  return static_cast<std::int64_t>(ts.tv_sec) * 1'000'000'000 + ts.tv_nsec;
}

const char* status_name(Status s) {
  switch (s) {
    case Status::kOk:
      return "ok";
    case Status::kNoData:
      return "no_data";
    case Status::kInvalid:
      return "invalid";
    case Status::kBusy:
      return "busy";
    case Status::kIoError:
      return "io_error";
    case Status::kNotOpen:
      return "not_open";
    case Status::kBadArgument:
      return "bad_argument";
  }
  return "?";
}

std::size_t parse_list(const char* s, double* out, std::size_t cap) {
  std::size_t n = 0;
  while (s != nullptr && *s != '\0' && n < cap) {
    char* end = nullptr;
    out[n++] = std::strtod(s, &end);
    if (end == s) break;
    s = *end == ',' ? end + 1 : end;
  }
  return n;
}

int usage() {
  std::fprintf(stderr,
               "usage: can_bus_driver [--iface I] [--node-id N] [--seconds S] [--rate HZ] [--esc-map a,b,..] "
               "[--thrust f,..] [--thrust2 T:f,..] [--health ok|warning|error] [--final-zero] [--zero-only]\n");
  return 64;
}

}  // namespace

int main(int argc, char** argv) {
  std::string iface = "vcan0";
  int node_id = 10;
  double seconds = 3.0;
  double rate = 50.0;
  double map[8] = {0, 1, 2, 3, 4, 5, 6, 7};
  std::size_t n_map = 8;
  double thrust[8] = {};
  double thrust2[8] = {};
  double t2 = -1.0;
  std::string health = "ok";
  std::string trigger;
  bool final_zero = false;
  bool zero_only = false;
  for (int i = 1; i < argc; ++i) {
    const std::string a = argv[i];
    const char* v = i + 1 < argc ? argv[i + 1] : nullptr;
    if (a == "--final-zero") {
      final_zero = true;
    } else if (a == "--zero-only") {
      zero_only = true;
    } else if (v == nullptr) {
      return usage();
    } else if (a == "--iface") {
      iface = v, ++i;
    } else if (a == "--node-id") {
      node_id = std::atoi(v), ++i;
    } else if (a == "--seconds") {
      seconds = std::atof(v), ++i;
    } else if (a == "--rate") {
      rate = std::atof(v), ++i;
    } else if (a == "--esc-map") {
      n_map = parse_list(v, map, 8), ++i;
    } else if (a == "--thrust") {
      parse_list(v, thrust, 8), ++i;
    } else if (a == "--thrust2") {
      const char* colon = std::strchr(v, ':');
      if (colon == nullptr) return usage();
      t2 = std::atof(v);
      parse_list(colon + 1, thrust2, 8), ++i;
    } else if (a == "--thrust2-file") {  // switch to --thrust2's setpoints once this file exists
      trigger = v, ++i;
    } else if (a == "--health") {
      health = v, ++i;
    } else {
      return usage();
    }
  }
  std::setvbuf(stdout, nullptr, _IOLBF, 0);  // the scenarios react to lines as they come
  struct stat st {};
  const std::string sys = "/sys/class/net/" + iface;
  if (::stat(sys.c_str(), &st) != 0) {
    std::printf("SKIP no %s\n", iface.c_str());
    return 77;
  }

  DroneCanBusConfig c;
  c.interface_name = iface.c_str();
  c.node_id = static_cast<std::uint8_t>(node_id);
  c.thruster_count = n_map;
  for (std::size_t i = 0; i < n_map; ++i) c.thrusters[i].esc_index = static_cast<std::uint8_t>(map[i]);
  DroneCanThrusterBus bus(c);
  const Status os = bus.open();
  if (os != Status::kOk) {
    std::printf("OPEN_FAILED status=%s text=\"%s\"\n", status_name(os), bus.error_text());
    return 2;
  }
  if (health == "warning") bus.set_health(rov::dronecan::NodeHealth::kWarning);
  if (health == "error") bus.set_health(rov::dronecan::NodeHealth::kError);

  const std::int64_t t0 = mono_ns();
  std::printf("READY t=0\n");
  std::fflush(stdout);
  if (zero_only) {
    bus.poll(t0);
    const Status s = bus.write_zero();
    std::printf("WRITE_ZERO status=%s\n", status_name(s));
  }

  const auto period_ns = static_cast<std::int64_t>(1e9 / rate);
  const auto cycles = zero_only ? 0 : static_cast<long>(seconds * rate);
  std::int64_t last_seen[8] = {};
  int alive[8] = {-1, -1, -1, -1, -1, -1, -1, -1};
  bool node_reported[128] = {};
  auto ctrl = rov::hal::linux_can::ControllerState::kErrorActive;
  bool zp = false;
  Status last_write = Status::kOk;
  bool second = false;
  double prev_t = 0.0;  // time of the previous cycle (ALIVE lines carry it)
  std::int64_t next = t0;
  // STATE after poll() (an error frame just read) and after write() (the forced zero went out).
  auto report_state = [&](double t) {
    if (bus.controller_state() != ctrl || bus.zero_pending() != zp) {
      ctrl = bus.controller_state();
      zp = bus.zero_pending();
      std::printf("STATE t=%.4f controller=%s zero_pending=%d\n", t, rov::hal::linux_can::to_string(ctrl), zp ? 1 : 0);
    }
  };
  for (long k = 0; k < cycles; ++k) {
    next += period_ns;
    timespec wake{static_cast<time_t>(next / 1'000'000'000), static_cast<long>(next % 1'000'000'000)};
    while (clock_nanosleep(CLOCK_MONOTONIC, TIMER_ABSTIME, &wake, nullptr) != 0) {
    }
    const std::int64_t now = mono_ns();
    const double t = static_cast<double>(now - t0) * 1e-9;
    bus.poll(now);
    report_state(t);
    rov::hal::ThrusterSetpoints sp;
    sp.count = n_map;
    if (!second && !trigger.empty() && ::stat(trigger.c_str(), &st) == 0) {
      second = true;
      std::printf("SWITCH t=%.4f\n", t);
    }
    if (!second && t2 >= 0.0 && t >= t2) second = true;
    for (std::size_t i = 0; i < n_map; ++i) sp.thrust[i] = second ? thrust2[i] : thrust[i];
    const Status ws = bus.write(sp);
    if (ws != last_write) {
      std::printf("WRITE t=%.4f status=%s\n", t, status_name(ws));
      last_write = ws;
    }
    for (std::size_t i = 0; i < n_map; ++i) {
      const rov::hal::EscTelemetry e = bus.esc(i);
      if (e.ever_seen && e.last_seen_ns != last_seen[i]) {
        last_seen[i] = e.last_seen_ns;
        std::printf(
            "ESC t=%.4f thruster=%zu esc_index=%d node=%u rpm=%d voltage=%.6g current=%.6g temperature=%.6g "
            "power=%u error_count=%u\n",
            static_cast<double>(e.last_seen_ns - t0) * 1e-9, i, static_cast<int>(map[i]), e.node_id, e.rpm,
            static_cast<double>(e.voltage_v), static_cast<double>(e.current_a), static_cast<double>(e.temperature_k),
            e.power_rating_pct, e.error_count);
      }
      const int a = bus.esc_alive(i, now) ? 1 : 0;
      if (a != alive[i] && (alive[i] != -1 || a == 1)) {
        std::printf("ALIVE t=%.4f thruster=%zu alive=%d prev_t=%.4f\n", t, i, a, prev_t);
      }
      if (a != alive[i] && (alive[i] != -1 || a == 1)) alive[i] = a;
    }
    report_state(t);
    for (int n = 1; n < 128; ++n) {
      const auto rn = bus.remote_node(static_cast<std::uint8_t>(n));
      if (rn.ever_seen && !node_reported[n]) {
        node_reported[n] = true;
        std::printf("NODE t=%.4f node=%d health=%u mode=%u uptime=%u\n", t, n, rn.health, rn.mode, rn.uptime_sec);
      }
    }
  }
  if (final_zero) std::printf("WRITE_ZERO status=%s\n", status_name(bus.write_zero()));
  bus.poll(mono_ns());
  const auto& k = bus.counters();
  const auto& cs = bus.codec_stats();
  using rov::dronecan::RxDrop;
  std::printf(
      "COUNTERS tx_frames=%u tx_transfers=%u tx_raw_commands=%u tx_node_status=%u tx_enobufs=%u tx_eagain=%u "
      "tx_dropped_transfers=%u tx_partial=%u tx_errors=%u tx_forced_zero=%u rx_frames=%u rx_esc_status=%u "
      "rx_node_status=%u rx_codec=%u rx_codec_missing_start=%u rx_codec_bad_crc=%u rx_codec_wrong_toggle=%u "
      "rx_bad_payload=%u rx_unknown_esc_index=%u rx_kernel_overflow=%u "
      "err_frames=%u err_bus_off=%u err_controller=%u err_tx_timeout=%u err_ack=%u err_restarted=%u "
      "controller=%s\n",
      k.tx.frames, k.tx.transfers, k.tx.raw_commands, k.tx.node_status, k.tx.enobufs, k.tx.eagain,
      k.tx.dropped_transfers, k.tx.partial_transfers, k.tx.errors, k.tx.forced_zero, k.rx.frames, k.rx.esc_status,
      k.rx.node_status, k.rx.codec, cs.count(RxDrop::kMissingStart), cs.count(RxDrop::kBadCrc),
      cs.count(RxDrop::kWrongToggle), k.rx.bad_payload, k.rx.unknown_esc_index, k.rx.kernel_overflow, k.err.frames,
      k.err.bus_off, k.err.controller, k.err.tx_timeout, k.err.ack, k.err.restarted,
      rov::hal::linux_can::to_string(bus.controller_state()));
  std::fflush(stdout);
  return 0;
}
