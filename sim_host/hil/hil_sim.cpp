#include "hil_sim.hpp"

#include <arpa/inet.h>
#include <poll.h>
#include <signal.h>
#include <sys/socket.h>
#include <sys/un.h>
#include <unistd.h>

#include <algorithm>
#include <atomic>
#include <cerrno>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <ctime>
#include <optional>
#include <thread>
#include <vector>

#include "atomic_file.hpp"
#include "csv_writer.hpp"
#include "depth_i2c.hpp"
#include "dvl_server.hpp"
#include "environment.hpp"
#include "esc_bus.hpp"
#include "mru_out.hpp"
#include "rov/config/six_dof.hpp"
#include "rov/core/allocation.hpp"
#include "vehicle_plant.hpp"

namespace rov::sim::hil {

namespace {

namespace dc = rov::dronecan;

constexpr std::int64_t kMruPeriodNs = 20'000'000;  // 50 Hz
constexpr double kMaxSubstepS = 0.002;
constexpr double kRadToDeg = 180.0 / M_PI;

std::atomic<bool> g_stop{false};
extern "C" void on_stop_signal(int) { g_stop.store(true); }

std::int64_t now_ns(clockid_t c) {
  timespec ts{};
  ::clock_gettime(c, &ts);
  return static_cast<std::int64_t>(ts.tv_sec) * 1'000'000'000 + ts.tv_nsec;
}
std::int64_t mono_ns() { return now_ns(CLOCK_MONOTONIC); }

timespec to_timespec(std::int64_t ns) {
  timespec ts{};
  ts.tv_sec = static_cast<time_t>(ns / 1'000'000'000);
  ts.tv_nsec = static_cast<long>(ns % 1'000'000'000);
  return ts;
}

void sleep_until(std::int64_t t_ns) {
  const timespec ts = to_timespec(t_ns);
  while (::clock_nanosleep(CLOCK_MONOTONIC, TIMER_ABSTIME, &ts, nullptr) == EINTR && !g_stop.load()) {
  }
}

/// One command line to the firmware's socket (one connection, several lines, one reply line
/// each). Empty string on a connection failure.
std::string send_lines(const std::string& path, const std::vector<std::string>& lines) {
  const int fd = ::socket(AF_UNIX, SOCK_STREAM | SOCK_CLOEXEC, 0);
  if (fd < 0) return {};
  sockaddr_un addr{};
  addr.sun_family = AF_UNIX;
  if (path.size() >= sizeof addr.sun_path) {
    ::close(fd);
    return {};
  }
  std::memcpy(addr.sun_path, path.c_str(), path.size() + 1);
  if (::connect(fd, reinterpret_cast<const sockaddr*>(&addr), sizeof addr) != 0) {
    ::close(fd);
    return {};
  }
  timeval tv{};
  tv.tv_sec = 5;
  (void)::setsockopt(fd, SOL_SOCKET, SO_RCVTIMEO, &tv, sizeof tv);
  std::string all;
  for (const auto& l : lines) all += l + "\n";
  if (::send(fd, all.data(), all.size(), MSG_NOSIGNAL) != static_cast<ssize_t>(all.size())) {
    ::close(fd);
    return {};
  }
  std::string reply;
  std::size_t got = 0;
  char buf[4096];
  while (got < lines.size()) {
    const ssize_t n = ::recv(fd, buf, sizeof buf, 0);
    if (n <= 0) break;
    reply.append(buf, static_cast<std::size_t>(n));
    got = static_cast<std::size_t>(std::count(reply.begin(), reply.end(), '\n'));
  }
  ::close(fd);
  return reply;
}

double wrap360(double deg) {
  double h = std::fmod(deg, 360.0);
  if (h < 0.0) h += 360.0;
  return h;
}

/// The operator: arms the firmware at arm_at_s (for ALT_HOLD and POSHOLD once its `status`
/// shows the depth, or the position, they need), selects [hil] operator_mode if set (ALT_HOLD
/// and POSHOLD: then the first set-point's depth and each later change go as `depth M`), then
/// sends each set-point's heading at its time. A heading change beyond 170 deg goes as
/// several `heading` lines in one write (the firmware takes the nearest equivalent angle per
/// line and reads up to 4 lines per cycle, so they land in one cycle): the continuous
/// reference follows the set-point's yaw.
class Operator {
 public:
  Operator(std::string socket_path, const ScenarioSpec& spec, double arm_at_s, std::string mode, std::int64_t start_ns)
      : path_(std::move(socket_path)), spec_(spec), arm_at_s_(arm_at_s), mode_(std::move(mode)), start_ns_(start_ns) {}

  void run() {
    sleep_until(start_ns_ + static_cast<std::int64_t>(arm_at_s_ * 1e9));
    const std::int64_t give_up = mono_ns() + 60'000'000'000;
    const bool depth_mode = mode_ == "ALT_HOLD" || mode_ == "POSHOLD";
    if (depth_mode) {
      // As an operator would: arm once the firmware has the depth (and, for POSHOLD, the
      // position) its mode needs; the sensors come up a moment after the firmware starts.
      const std::int64_t w0 = mono_ns();
      const char* need = mode_ == "POSHOLD" ? "nav_position=ok" : "nav_depth=ok";
      while (!g_stop.load() && !stop_.load() && mono_ns() < give_up &&
             send_lines(path_, {"status"}).find(need) == std::string::npos) {
        ::usleep(100'000);
      }
      std::printf("rov_sim hil: operator: %s after %.2f s\n", need, static_cast<double>(mono_ns() - w0) * 1e-9);
      std::fflush(stdout);
    }
    while (!g_stop.load() && !stop_.load() && mono_ns() < give_up) {
      (void)send_lines(path_, {"clear"});
      const std::int64_t t = mono_ns();
      const std::string r = send_lines(path_, {"arm"});
      if (r.rfind("ok armed", 0) == 0) {
        t0_ns_.store(t);
        std::printf("rov_sim hil: armed the firmware (scenario time 0)\n");
        std::fflush(stdout);
        break;
      }
      if (!r.empty()) last_reply_ = r;
      ::usleep(200'000);
    }
    const std::int64_t t0 = t0_ns_.load();
    if (t0 == 0) return;
    if (!mode_.empty()) {
      std::string r = send_lines(path_, {"mode " + mode_});
      while (!r.empty() && r.back() == '\n') r.pop_back();
      std::printf("rov_sim hil: operator: mode %s: %s\n", mode_.c_str(), r.c_str());
      std::fflush(stdout);
    }
    double ref_deg = spec_.initial_pose[5] * kRadToDeg;
    double ref_depth_m = std::nan("");  // the first set-point's depth always goes (the scenario's reference from 0)
    for (const auto& sp : spec_.setpoints) {
      const double yaw_deg = sp.pose[5] * kRadToDeg;
      sleep_until(t0 + static_cast<std::int64_t>(sp.t_s * 1e9));
      if (g_stop.load() || stop_.load()) return;
      if (depth_mode && !(std::fabs(sp.pose[2] - ref_depth_m) <= 1e-9)) {
        char line[64];
        std::snprintf(line, sizeof line, "depth %.4f", sp.pose[2]);
        std::string r = send_lines(path_, {line});
        while (!r.empty() && r.back() == '\n') r.pop_back();
        std::printf("rov_sim hil: operator: t=%.3f %s: %s\n", static_cast<double>(mono_ns() - t0) * 1e-9, line,
                    r.c_str());
        std::fflush(stdout);
        ref_depth_m = sp.pose[2];
      }
      const double delta = yaw_deg - ref_deg;
      if (std::fabs(delta) < 1e-9) continue;
      const int parts = static_cast<int>(std::ceil(std::fabs(delta) / 170.0));
      std::vector<std::string> lines;
      for (int k = 1; k <= parts; ++k) {
        char line[64];
        std::snprintf(line, sizeof line, "heading %.4f", wrap360(ref_deg + delta * k / parts));
        lines.emplace_back(line);
      }
      (void)send_lines(path_, lines);
      ref_deg = yaw_deg;
    }
  }
  void stop() { stop_.store(true); }
  [[nodiscard]] std::int64_t t0_ns() const { return t0_ns_.load(); }
  [[nodiscard]] const std::string& last_reply() const { return last_reply_; }

 private:
  std::string path_;
  const ScenarioSpec& spec_;
  double arm_at_s_;
  std::string mode_;
  std::int64_t start_ns_;
  std::atomic<std::int64_t> t0_ns_{0};
  std::atomic<bool> stop_{false};
  std::string last_reply_;
};

std::uint32_t xorshift(std::uint32_t& s) {
  s ^= s << 13;
  s ^= s >> 17;
  s ^= s << 5;
  return s;
}

struct MruRow {
  std::int64_t mono_ns, real_ns;  ///< just before write() (the bytes cannot be read before)
  int state;
  std::int64_t written_ns;  ///< CLOCK_MONOTONIC after write() returned
};
struct CmdRow {
  std::int64_t mono_ns;
  int all_zero;
  int count;
};

}  // namespace

int run_hil(const HilOptions& opt, const ScenarioSpec& spec, const HilSpec& hil, const PilotSpec& pilot_spec) {
  const auto& veh = spec.vehicle;
  const std::size_t p = veh.thrusters.size();
  if (p == 0 || p > kMaxEscs) {
    std::fprintf(stderr, "rov_sim hil: the vehicle needs 1..8 thrusters\n");
    return 1;
  }
  // The simulated vehicle, as run_scenario builds it.
  core::VehicleParams<double> plant_params = veh.params;
  plant_params.mass_kg *= spec.plant_mass_scale;
  plant_params.weight_n *= spec.plant_mass_scale;
  std::vector<PlantThruster> pts;
  EscNodesConfig ec;
  ec.node_base = hil.esc_node_base;
  ec.timeout_ns = static_cast<std::int64_t>(hil.esc_timeout_s * 1e9);
  std::array<int, kMaxEscs> esc_of{};  // thruster -> ESC index
  std::size_t esc_count = 0;
  for (std::size_t j = 0; j < p; ++j) {
    const auto& t = veh.thrusters[j];
    if (t.esc_index < 0 || static_cast<std::size_t>(t.esc_index) >= kMaxEscs) {
      std::fprintf(stderr, "rov_sim hil: thruster %zu: esc_index %d outside 0..7\n", j + 1, t.esc_index);
      return 1;
    }
    PlantThruster pt;
    pt.column = core::thruster_column<double>(Eigen::Vector3d(t.position_m[0], t.position_m[1], t.position_m[2]),
                                              Eigen::Vector3d(t.direction[0], t.direction[1], t.direction[2]));
    pt.curve = config::thrust_curve(t);
    pt.time_constant_s = t.time_constant_s * spec.thruster_time_constant_scale[j];
    pts.push_back(pt);
    esc_of[j] = t.esc_index;
    ec.curves[static_cast<std::size_t>(t.esc_index)] = pt.curve;
    ec.reversed[static_cast<std::size_t>(t.esc_index)] = t.reversed;
    esc_count = std::max(esc_count, static_cast<std::size_t>(t.esc_index) + 1);
  }
  ec.esc_count = esc_count;
  // The sea (scenario [environment], [sensors.mru]; sim_host/plant/environment.hpp): the plant's
  // thrusters off their curves (the ESC nodes keep the nominal ones), the current, MRU noise.
  const ThrusterSpread spread = draw_thruster_spread(spec.thruster_spread, p, spec.environment_seed);
  for (std::size_t j = 0; j < p && j < spread.gain.size(); ++j) {
    pts[j].gain = spread.gain[j];
    pts[j].curve.deadband = std::clamp(pts[j].curve.deadband + spread.deadband_offset[j], 0.0, 0.5);
  }
  std::optional<OceanCurrent> current;
  if (spec.current.any()) current.emplace(spec.current, spec.environment_seed);
  MotionNoise mru_noise(spec.motion_noise, spec.sensors.seed);
  const bool noisy_mru = spec.motion_noise.any();
  VehiclePlant plant(plant_params, pts);
  Eigen::Matrix<double, 6, 1> eta0;
  for (int i = 0; i < 6; ++i) eta0(i) = spec.initial_pose[static_cast<std::size_t>(i)];
  plant.set_state(eta0, Eigen::Matrix<double, 6, 1>::Zero());
  Eigen::Matrix<double, 6, Eigen::Dynamic> B(6, static_cast<Eigen::Index>(p));
  for (std::size_t j = 0; j < p; ++j) B.col(static_cast<Eigen::Index>(j)) = pts[j].column;

  // The depth sensor (--depth-i2c), first: a node that cannot be opened stops the run before
  // anything else is opened.
  std::optional<DepthI2c> depth;
  if (!opt.depth_i2c.empty()) {
    depth.emplace(spec.sensors.depth, spec.sensors.seed);
    if (auto e = depth->open(opt.depth_i2c, mono_ns()); !e.empty()) {
      std::fprintf(stderr, "rov_sim hil: depth: %s\n", e.c_str());
      return 1;
    }
    const double run_s = (opt.duration_s >= 0.0 ? opt.duration_s : spec.duration_s) + hil.arm_at_s + 70.0;
    depth->reserve_log(static_cast<std::size_t>(std::min(run_s, 1e4) * 1e9 / DepthI2c::kPeriodNs) + 64);
    const auto& dc = spec.sensors.depth;
    std::printf(
        "rov_sim hil: Bar30 (MS5837-30BA) on %s address 0x76 (i2c-stub), surface %.1f Pa, rho %.1f kg/m^3, noise "
        "%.1f Pa\n",
        depth->node().c_str(), dc.surface_pressure_pa, dc.density_kg_m3, dc.noise_pa);
  }

  EscNodes nodes(ec);
  EscBus bus;
  if (const char* e = bus.open(opt.can_interface.c_str()); *e != '\0') {
    std::fprintf(stderr, "rov_sim hil: CAN %s: %s\n", opt.can_interface.c_str(), e);
    return 1;
  }
  MruOut mru;
  if (auto e = mru.open(opt.mru_link); !e.empty()) {
    std::fprintf(stderr, "rov_sim hil: MRU: %s\n", e.c_str());
    return 1;
  }
  // The DVL (--dvl): its clock starts here, with its first ping.
  std::optional<DvlEndpoint> dvl;
  if (!opt.dvl.empty()) {
    dvl.emplace(spec.sensors.dvl, spec.sensors.seed);
    if (auto e = dvl->open(opt.dvl_addr, mono_ns()); !e.empty()) {
      std::fprintf(stderr, "rov_sim hil: DVL: %s\n", e.c_str());
      mru.close();
      return 1;
    }
    const double run_s = (opt.duration_s >= 0.0 ? opt.duration_s : spec.duration_s) + hil.arm_at_s + 70.0;
    dvl->reserve_log(static_cast<std::size_t>(std::min(run_s, 1e5) * 16.0) + 64);
    char a[INET_ADDRSTRLEN] = "?";
    (void)::inet_ntop(AF_INET, &opt.dvl_addr.sin_addr, a, sizeof a);
    std::printf("rov_sim hil: DVL A50 (TCP JSON) on %s:%u, seabed at %.2f m\n", a,
                static_cast<unsigned>(dvl->server().port()), spec.sensors.dvl.seabed_depth_m);
  }
  std::printf("rov_sim hil: MRU on %s%s%s, ESC nodes %d..%d on %s\n", mru.slave_path().c_str(),
              opt.mru_link.empty() ? "" : " linked at ", opt.mru_link.c_str(), hil.esc_node_base,
              hil.esc_node_base + static_cast<int>(esc_count) - 1, opt.can_interface.c_str());
  std::fflush(stdout);

  struct sigaction sa {};
  sa.sa_handler = on_stop_signal;
  sigemptyset(&sa.sa_mask);
  sigaction(SIGINT, &sa, nullptr);
  sigaction(SIGTERM, &sa, nullptr);
  signal(SIGPIPE, SIG_IGN);

  const double duration = opt.duration_s >= 0.0 ? opt.duration_s : spec.duration_s;
  const std::int64_t start = mono_ns();
  const std::int64_t real_offset = now_ns(CLOCK_REALTIME) - mono_ns();  // realtime = mono + offset
  Operator op(opt.command_socket, spec, hil.arm_at_s, hil.operator_mode, start);
  std::thread op_thread;
  if (!opt.command_socket.empty()) op_thread = std::thread([&op] { op.run(); });
  auto t0_ns = [&]() -> std::int64_t { return opt.command_socket.empty() ? start : op.t0_ns(); };
  // The pilot (--mavlink): a MAVLink ground station in its own thread, on the same clock.
  Pilot pilot(pilot_spec, opt.mavlink_addr, opt.mavlink);
  std::thread pilot_thread;
  if (!opt.mavlink.empty()) {
    if (auto e = pilot.open(duration + hil.arm_at_s + 70.0); !e.empty()) {
      std::fprintf(stderr, "rov_sim hil: pilot: %s\n", e.c_str());
      op.stop();
      if (op_thread.joinable()) op_thread.join();
      return 1;
    }
    std::printf("rov_sim hil: pilot: MAVLink 2 ground station (sysid 255, compid 190) to %s, %zu [[pilot]] rows\n",
                opt.mavlink.c_str(), pilot_spec.rows.size());
    std::fflush(stdout);
    pilot_thread = std::thread([&pilot, &t0_ns, start] { pilot.run(start, t0_ns); });
  }

  // Logs, preallocated, for at most kMaxLoggedS of scenario time (a run without a scenario lasts
  // 1e5 s: its full log would not fit in memory); past that the simulation goes on unlogged.
  constexpr double kMaxLoggedS = 1800.0;
  if (duration > kMaxLoggedS) {
    std::printf("rov_sim hil: logs keep the first %.0f s of the run\n", kMaxLoggedS);
    std::fflush(stdout);
  }
  const std::size_t ncols = 1 + 6 + 6 + 6 + 6 + 6 + 2 * p + 22 + 6 + 1;
  const auto max_rows = static_cast<std::size_t>(std::min(duration, kMaxLoggedS) / 0.02) + 16;
  std::vector<double> rows;
  rows.reserve(ncols * max_rows);
  std::vector<MruRow> mru_log;
  mru_log.reserve(max_rows + static_cast<std::size_t>(hil.arm_at_s * 50.0) + 3100);
  std::vector<CmdRow> cmd_log;
  cmd_log.reserve(2 * mru_log.capacity());

  std::int64_t plant_t = start;
  std::array<double, VehiclePlant::kMaxThrusters> u{};
  std::array<double, VehiclePlant::kMaxThrusters> fc{};  // thrust the ESCs are driving toward [N]
  std::int64_t next_mru = start + kMruPeriodNs;
  const auto esc_period = static_cast<std::int64_t>(1e9 / hil.esc_rate_hz);
  std::array<std::int64_t, kMaxEscs> next_status{};
  for (std::size_t e = 0; e < esc_count; ++e)
    next_status[e] = start + esc_period * static_cast<std::int64_t>(e) / static_cast<std::int64_t>(esc_count);
  std::int64_t next_node = start;
  std::int64_t next_flood = 0;
  std::uint64_t mru_missed = 0, flood_sent = 0;
  bool have_frozen = false;
  MruValues frozen{};
  std::uint32_t rng = 0x12345678U;
  bool failed_arm = false;

  auto scen_t = [&](std::int64_t t) {
    const std::int64_t z = t0_ns();
    return z == 0 ? -1.0 : static_cast<double>(t - z) * 1e-9;
  };
  auto fault_on = [&](FaultKind k, double t, int esc = -1) -> const Fault* {
    for (const auto& f : hil.faults)
      if (f.kind == k && (esc < 0 || f.esc == esc) && f.active(t)) return &f;
    return nullptr;
  };
  auto advance_to = [&](std::int64_t t) {
    while (plant_t < t) {
      const std::int64_t step = std::min<std::int64_t>(t - plant_t, 100'000'000);
      const double h = static_cast<double>(step) * 1e-9;
      if (current) {
        const Eigen::Vector3d v_c = current->velocity_ned();
        current->step(h);
        plant.set_current(v_c, (current->velocity_ned() - v_c) / h);
      }
      plant.advance(h, std::max(1, static_cast<int>(std::ceil(h / kMaxSubstepS))));
      plant_t += step;
    }
  };
  // Latches the thrusters' commands at time t: the ESC's command (or timeout), then faults.
  auto latch = [&](std::int64_t t) {
    const double st = scen_t(t);
    for (std::size_t j = 0; j < p; ++j) {
      const auto e = static_cast<std::size_t>(esc_of[j]);
      double f = nodes.commanded_thrust(e, t);
      double uj = f == 0.0 ? 0.0 : nodes.thruster_command(e);
      if (st >= 0.0) {
        if (fault_on(FaultKind::kEscSilent, st, esc_of[j]) != nullptr) {
          f = 0.0;
          uj = 0.0;
        } else if (const Fault* s = fault_on(FaultKind::kEscStuck, st, esc_of[j])) {
          uj = pts[j].curve.command(s->thrust_n);
          f = pts[j].curve.thrust(uj);
        }
      }
      u[j] = uj;
      fc[j] = f;
    }
    plant.command(u);
  };

  bool done = false;
  while (!g_stop.load() && !done) {
    std::int64_t deadline = std::min(next_mru, next_node);
    for (std::size_t e = 0; e < esc_count; ++e) deadline = std::min(deadline, next_status[e]);
    if (next_flood != 0) deadline = std::min(deadline, next_flood);
    if (dvl) deadline = std::min(deadline, dvl->next_deadline_ns());
    if (depth) deadline = std::min(deadline, depth->next_deadline_ns());
    // Wait for RawCommands until the next deadline.
    for (;;) {
      const std::int64_t now = mono_ns();
      if (now >= deadline || g_stop.load()) break;
      pollfd pfd{bus.fd(), POLLIN, 0};
      const timespec rel = to_timespec(deadline - now);
      const int r = ::ppoll(&pfd, 1, &rel, nullptr);
      if (r > 0 && (pfd.revents & POLLIN) != 0) {
        bus.drain(nodes, [&](std::int64_t stamp) {
          advance_to(stamp);
          latch(stamp);
          bool zero = true;
          for (std::size_t e = 0; e < esc_count; ++e) zero = zero && nodes.last_raw(e) == 0;
          if (cmd_log.size() < cmd_log.capacity())
            cmd_log.push_back(CmdRow{stamp, zero ? 1 : 0, static_cast<int>(nodes.commands())});
        });
      } else if (r == 0) {
        sleep_until(deadline);  // ppoll may return a little early
      }
    }
    if (g_stop.load()) break;
    const std::int64_t now = mono_ns();
    advance_to(now);
    latch(now);
    const double st = scen_t(now);
    if (!opt.command_socket.empty() && op.t0_ns() == 0 &&
        now - start > static_cast<std::int64_t>((hil.arm_at_s + 60.0) * 1e9)) {
      failed_arm = true;
      break;
    }
    if (st >= duration) done = true;

    // Bus flood.
    const Fault* flood = st >= 0.0 ? fault_on(FaultKind::kBusFlood, st) : nullptr;
    if (flood != nullptr) {
      const auto period = static_cast<std::int64_t>(1e9 / flood->rate_hz);
      if (next_flood == 0) next_flood = now;
      int burst = 0;
      while (next_flood <= now && burst < 64) {
        dc::CanFrame f{};
        dc::MessageId id;
        id.priority = static_cast<std::uint8_t>(flood->priority);
        id.data_type_id = 20000;  // not a type the firmware listens to
        id.source_node_id = 99;
        (void)dc::compose_message_id(id, f.id);
        f.len = 8;
        for (int k = 0; k < 7; ++k) f.data[k] = static_cast<std::uint8_t>(xorshift(rng));
        f.data[7] = dc::make_tail(true, true, false, static_cast<std::uint8_t>(flood_sent & 31U));
        (void)bus.send(&f, 1);
        ++flood_sent;
        next_flood += period;
        ++burst;
      }
      if (next_flood <= now) next_flood = now + period;  // could not keep up: skip
    } else {
      next_flood = 0;
    }

    // ESC telemetry.
    for (std::size_t e = 0; e < esc_count; ++e) {
      if (now < next_status[e]) continue;
      next_status[e] += esc_period;
      if (next_status[e] <= now) next_status[e] = now + esc_period;
      if (st >= 0.0 && fault_on(FaultKind::kEscSilent, st, static_cast<int>(e)) != nullptr) continue;
      double thrust = 0.0;
      for (std::size_t j = 0; j < p; ++j)
        if (static_cast<std::size_t>(esc_of[j]) == e) thrust = plant.thrust(j);
      dc::CanFrame frames[dc::kEscStatusFrames];
      const std::size_t n = nodes.esc_status_frames(e, thrust, frames, dc::kEscStatusFrames);
      (void)bus.send(frames, n);
    }
    if (now >= next_node) {
      next_node += 1'000'000'000;
      for (std::size_t e = 0; e < esc_count; ++e) {
        if (st >= 0.0 && fault_on(FaultKind::kEscSilent, st, static_cast<int>(e)) != nullptr) continue;
        dc::CanFrame f[1];
        const auto up = static_cast<std::uint32_t>((now - start) / 1'000'000'000);
        (void)bus.send(f, nodes.node_status_frame(e, up, f, 1));
      }
    }

    // The depth sensor's ADC register, then the DVL's server, pings and reports (before the
    // MRU, which goes last).
    if (depth) depth->step(now, st, plant.eta(), hil.faults);
    if (dvl) dvl->service(now, st, plant.eta(), plant.nu(), hil.faults, real_offset);

    // MRU telegrams.
    if (now >= next_mru) {
      next_mru += kMruPeriodNs;
      if (next_mru <= now) {  // the loop was late by a whole period: skip, never bunch
        const std::int64_t behind = (now - next_mru) / kMruPeriodNs + 1;
        mru_missed += static_cast<std::uint64_t>(behind);
        next_mru += behind * kMruPeriodNs;
      }
      MruValues v = mru_values(plant.eta(), plant.nu(), eta0(2));
      if (noisy_mru) {
        std::array<double, 6> e{}, n{};
        for (int i = 0; i < 6; ++i) {
          e[static_cast<std::size_t>(i)] = plant.eta()(i);
          n[static_cast<std::size_t>(i)] = plant.nu()(i);
        }
        mru_noise.apply(e, n);
        v = mru_values(Eigen::Map<const Eigen::Matrix<double, 6, 1>>(e.data()),
                       Eigen::Map<const Eigen::Matrix<double, 6, 1>>(n.data()), eta0(2));
      }
      int state = 0;
      char buf[256];
      std::size_t n = 0;
      if (st >= 0.0 && fault_on(FaultKind::kMruSilent, st) != nullptr) {
        state = 1;
      } else if (st >= 0.0 && fault_on(FaultKind::kMruGarbage, st) != nullptr) {
        state = 2;
        // A sentence with a wrong checksum, then binary noise.
        n = format_psxn_pair(v, buf, sizeof buf);
        if (n > 8) buf[n - 4] = buf[n - 4] == '0' ? '1' : '0';
        for (int k = 0; k < 40 && n < sizeof buf; ++k) buf[n++] = static_cast<char>(xorshift(rng) & 0xFFU);
      } else {
        if (st >= 0.0 && fault_on(FaultKind::kMruFrozen, st) != nullptr) {
          if (!have_frozen) frozen = v;
          have_frozen = true;
          v = frozen;
          state = 3;
        } else {
          have_frozen = false;
        }
        n = format_psxn_pair(v, buf, sizeof buf);
      }
      // CSV row at each tick from scenario time 0 (the state the telegram reports).
      if (st >= 0.0 && rows.size() + ncols <= rows.capacity()) {
        const auto& eta = plant.eta();
        const auto& nu = plant.nu();
        const double nan = std::nan("");
        rows.push_back(st);
        for (int i = 0; i < 6; ++i) rows.push_back(eta(i));
        for (int i = 0; i < 6; ++i) rows.push_back(nan);  // x_d: the firmware's, not known here
        for (int i = 0; i < 6; ++i) rows.push_back(nu(i));
        Eigen::VectorXd fcv(static_cast<Eigen::Index>(p)), fv(static_cast<Eigen::Index>(p));
        for (std::size_t j = 0; j < p; ++j) {
          fcv(static_cast<Eigen::Index>(j)) = fc[j];
          fv(static_cast<Eigen::Index>(j)) = plant.thrust(j);
        }
        const Eigen::Matrix<double, 6, 1> tau_c = B * fcv;
        const Eigen::Matrix<double, 6, 1> tau = B * fv;
        for (int i = 0; i < 6; ++i) rows.push_back(tau_c(i));
        for (int i = 0; i < 6; ++i) rows.push_back(tau(i));
        for (std::size_t j = 0; j < p; ++j) rows.push_back(fc[j]);
        for (std::size_t j = 0; j < p; ++j) rows.push_back(plant.thrust(j));
        for (int k = 0; k < 22 + 6 + 1; ++k) rows.push_back(nan);
      }
      // The telegram last: once it is written the simulator goes back to waiting, as a real
      // MRU does not compete with the firmware for the CPU (the VM's two emulated cores).
      // Stamped on both sides of write(): the firmware, woken by the pty, can run its whole cycle
      // and send its command before this process is scheduled again to read the clock after
      // write() (seen in the emulated VM); the answer is the first command after the start.
      const std::int64_t write_start = mono_ns();
      if (n > 0) (void)mru.write(buf, n);
      const std::int64_t written = mono_ns();
      if (mru_log.size() < mru_log.capacity())
        mru_log.push_back(MruRow{write_start, write_start + real_offset, state, written});
    }
    if (plant.singular() || !plant.eta().allFinite()) {
      std::fprintf(stderr, "rov_sim hil: the simulated vehicle diverged or reached pitch +-90 deg\n");
      break;
    }
  }
  op.stop();
  if (op_thread.joinable()) op_thread.join();
  pilot.stop();
  if (pilot_thread.joinable()) {
    pilot_thread.join();
    std::printf("%s\n", pilot.summary().c_str());
  }

  // Latency: MRU telegram write() started -> first RawCommand received after it (same clock);
  // counted: answers that came before this process's write() had returned.
  std::vector<double> lat_ms;
  std::size_t c = 0, before_return = 0;
  for (const auto& m : mru_log) {
    if (m.state != 0) continue;
    while (c < cmd_log.size() && cmd_log[c].mono_ns <= m.mono_ns) ++c;
    if (c < cmd_log.size() && cmd_log[c].mono_ns - m.mono_ns < 3 * kMruPeriodNs) {
      lat_ms.push_back(static_cast<double>(cmd_log[c].mono_ns - m.mono_ns) * 1e-6);
      if (cmd_log[c].mono_ns <= m.written_ns) ++before_return;
    }
  }
  std::sort(lat_ms.begin(), lat_ms.end());
  auto pct = [&](double q) {
    return lat_ms.empty() ? std::nan("") : lat_ms[static_cast<std::size_t>(q * static_cast<double>(lat_ms.size() - 1))];
  };
  std::printf(
      "rov_sim hil: %zu telegrams (%llu periods missed, %llu line flushes), %llu RawCommands (%u frames dropped by the "
      "codec), %llu flood frames, %llu CAN tx refused; telegram -> RawCommand latency p50 %.2f ms p99 %.2f ms max "
      "%.2f ms over %zu telegrams (%zu answered before the simulator's write() returned)\n",
      mru_log.size(), static_cast<unsigned long long>(mru_missed), static_cast<unsigned long long>(mru.flushes()),
      static_cast<unsigned long long>(nodes.commands()), nodes.rx_stats().dropped,
      static_cast<unsigned long long>(flood_sent), static_cast<unsigned long long>(bus.counters().tx_enobufs), pct(0.5),
      pct(0.99), lat_ms.empty() ? std::nan("") : lat_ms.back(), lat_ms.size(), before_return);
  if (dvl) {
    const auto& dvl_c = dvl->server().counters();
    std::printf(
        "rov_sim hil: DVL: %llu velocity and %llu position reports, %llu connections (%llu refused: full), %llu closed "
        "by the client, %llu dropped (not reading), %llu disconnect faults, %llu bytes received and discarded\n",
        static_cast<unsigned long long>(dvl->velocity_reports()),
        static_cast<unsigned long long>(dvl->position_reports()), static_cast<unsigned long long>(dvl_c.accepted),
        static_cast<unsigned long long>(dvl_c.refused_full), static_cast<unsigned long long>(dvl_c.peer_closed),
        static_cast<unsigned long long>(dvl_c.dropped_slow), static_cast<unsigned long long>(dvl_c.offline_periods),
        static_cast<unsigned long long>(dvl_c.rx_bytes));
  }
  if (depth) {
    std::printf(
        "rov_sim hil: depth: %llu ADC writes (%llu silent, %llu clamped), %llu write errors%s%s\n",
        static_cast<unsigned long long>(depth->writes()), static_cast<unsigned long long>(depth->silent_writes()),
        static_cast<unsigned long long>(depth->clamped()), static_cast<unsigned long long>(depth->write_errors()),
        depth->last_error().empty() ? "" : ": last ", depth->last_error().c_str());
    depth->close();
  }
  std::fflush(stdout);

  int rc = 0;
  if (failed_arm) {
    std::fprintf(stderr, "rov_sim hil: the firmware did not arm on %s (last reply: %s)\n", opt.command_socket.c_str(),
                 op.last_reply().c_str());
    rc = 1;
  }
  if (!opt.out_dir.empty()) {
    const std::string base = opt.out_dir + "/" + spec.name;
    ScenarioResult res;
    auto& cols = res.columns;
    cols.emplace_back("t");
    const char* eta_names[6] = {"x", "y", "z", "phi", "theta", "psi"};
    const char* nu_names[6] = {"u", "v", "w", "p", "q", "r"};
    const char* w_names[6] = {"X", "Y", "Z", "K", "M", "N"};
    for (auto nm : eta_names) cols.emplace_back(nm);
    for (auto nm : eta_names) cols.push_back(std::string(nm) + "_d");
    for (auto nm : nu_names) cols.emplace_back(nm);
    for (auto nm : w_names) cols.push_back(std::string("tau_c_") + nm);
    for (auto nm : w_names) cols.push_back(std::string("tau_") + nm);
    for (std::size_t j = 0; j < p; ++j) cols.push_back("f_c_" + std::to_string(j + 1));
    for (std::size_t j = 0; j < p; ++j) cols.push_back("f_" + std::to_string(j + 1));
    const char* groups[3] = {"M", "DL", "DQ"};
    for (auto g : groups)
      for (int i = 1; i <= 6; ++i) cols.push_back(std::string("th_") + g + std::to_string(i) + std::to_string(i));
    for (const char* nm : {"th_WmB", "th_BGx", "th_BGy", "th_BGz"}) cols.emplace_back(nm);
    for (auto nm : w_names) cols.push_back(std::string("f_a_") + nm);
    cols.emplace_back("desat");
    for (std::size_t r = 0; r + ncols <= rows.size(); r += ncols)
      res.rows.emplace_back(rows.begin() + static_cast<std::ptrdiff_t>(r),
                            rows.begin() + static_cast<std::ptrdiff_t>(r + ncols));
    std::string err = write_scenario_csv(base + ".csv", res);
    if (err.empty()) {
      AtomicFile f(base + "_mru.csv");
      if (f.ok()) {
        CsvWriter w(f.get());
        w.text("mono_ns,real_ns,state,written_ns").end_row();
        for (const auto& m : mru_log) w.num(m.mono_ns).num(m.real_ns).num(m.state).num(m.written_ns).end_row();
        (void)w.flush();  // a short write stays in ferror(), which commit() reports
        err = f.commit();
      } else {
        err = f.error();
      }
    }
    if (err.empty()) {
      AtomicFile f(base + "_cmd.csv");
      if (f.ok()) {
        CsvWriter w(f.get());
        w.text("mono_ns,real_ns,all_zero,count").end_row();
        for (const auto& m : cmd_log)
          w.num(m.mono_ns).num(m.mono_ns + real_offset).num(m.all_zero).num(m.count).end_row();
        (void)w.flush();  // a short write stays in ferror(), which commit() reports
        err = f.commit();
      } else {
        err = f.error();
      }
    }
    if (err.empty() && !opt.mavlink.empty()) err = pilot.write_logs(base);
    if (err.empty() && dvl) {
      AtomicFile f(base + "_dvl.csv");
      if (f.ok()) {
        CsvWriter w(f.get());
        w.text(
             "mono_ns,real_ns,tx_mono_ns,t,valid,vx,vy,vz,fom,altitude_m,true_vx,true_vy,true_vz,true_altitude_m,"
             "clients")
            .end_row();
        for (const auto& d : dvl->log()) {
          w.num(d.ping_ns).num(d.ping_ns + real_offset).num(d.tx_ns).num(d.t_s >= 0.0 ? d.t_s : std::nan(""));
          w.num(d.m.valid ? 1 : 0).num(d.m.v_m_s(0)).num(d.m.v_m_s(1)).num(d.m.v_m_s(2)).num(d.m.fom_m_s);
          w.num(d.m.altitude_m).num(d.m.true_v_m_s(0)).num(d.m.true_v_m_s(1)).num(d.m.true_v_m_s(2));
          w.num(d.m.true_altitude_m).num(d.clients).end_row();
        }
        (void)w.flush();  // a short write stays in ferror(), which commit() reports
        err = f.commit();
      } else {
        err = f.error();
      }
    }
    if (err.empty() && depth) {
      AtomicFile f(base + "_depth_i2c.csv");
      if (f.ok()) {
        CsvWriter w(f.get());
        w.text("mono_ns,real_ns,t,true_depth_m,pressure_pa,counts,state").end_row();
        for (const auto& d : depth->log()) {
          w.num(d.mono_ns).num(d.mono_ns + real_offset).num(d.t_s >= 0.0 ? d.t_s : std::nan(""));
          w.num(d.true_depth_m).num(d.pressure_pa).num(static_cast<std::int64_t>(d.counts)).num(d.state).end_row();
        }
        (void)w.flush();  // a short write stays in ferror(), which commit() reports
        err = f.commit();
      } else {
        err = f.error();
      }
    }
    if (!err.empty()) {
      std::fprintf(stderr, "rov_sim hil: %s\n", err.c_str());
      rc = 1;
    }
  }
  mru.close();
  return rc;
}

}  // namespace rov::sim::hil
