// The firmware's sample -> frames path without the kernel, for bench_sample_path and the
// allocation test tests/unit/firmware/test_sample_path_alloc.cpp (one fixture, so both
// measure the same code):
//
//   bytes of a $PSXN,24 + $PSXN,23 pair
//     -> rov::mru::MruParser and the 23/24 pairing into a MotionSample (PairingMru: the
//        serial backend's pure SampleAssembler, fed as SerialMru::feed() feeds it)
//     -> rov::hal::ControlCycle::run_once: SixDofIo::measurement, the 6-DOF controller's
//        step (rov::config::SixDofController), SixDofIo::setpoints (SixDofAllocator)
//     -> rov::hal::linux_can::DroneCanThrusterBus::write: thrust curve, int14, the DroneCAN
//        RawCommand transfer (rov::dronecan::encode_raw_command: CRC, tail bytes, 3 frames
//        for 8 ESCs), handed to a CanIo that only keeps the frames (SinkCanIo) instead of
//        the SocketCAN write.
//
// Controller, allocation and Io are built as FirmwareApp's constructor and init() build them
// (firmware/src/app.cpp), from firmware/rov_firmware.toml and its vehicle
// (sim_host/vehicles/bluerov2_heavy.toml); the bus configuration as main.cpp builds it. Not
// included: what FirmwareApp::cycle() adds around run_once() (supervisor, pilot modes, link
// failsafes, state and telemetry record), and the kernel (poll/read of the tty, CAN send).
//
// The telegram text is built once (TelegramSet): kPairs pairs whose angles and rates walk
// round one period of a slow roll/pitch/heading oscillation, so the controller is never fed
// a constant. Everything after construction is fixed storage (no heap).
#pragma once

#include <array>
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <cstdio>
#include <memory>
#include <string>

#include "app.hpp"  // rov::fw::FirmwareApp's Controller / Io / Cycle types, required_motion_mask()
#include "firmware_config.hpp"
#include "rov/config/six_dof.hpp"
#include "rov/dronecan/dronecan.hpp"
#include "rov/hal/control_cycle.hpp"
#include "rov/hal/hal.hpp"
#include "rov/hal/linux_can/can_io.hpp"
#include "rov/hal/linux_can/dronecan_thruster_bus.hpp"
#include "rov/hal/linux_serial/sample_assembler.hpp"
#include "rov/hal/six_dof_io.hpp"
#include "rov/mru/mru_parser.hpp"
#include "rov/mru/types.hpp"

namespace rov::bench {

/// Distinct telegram pairs, cycled through (one period of the oscillation).
inline constexpr std::size_t kPairs = 32;
/// One control period at the firmware's 50 Hz [ns] (the stamp advances by this per cycle).
inline constexpr std::int64_t kPeriodNs = 20'000'000;
/// First stamp [ns] (any CLOCK_MONOTONIC-like value).
inline constexpr std::int64_t kStartNs = 5'000'000'000;
/// Heading the telegrams oscillate about and the reference holds [deg].
inline constexpr double kHeadingDeg = 30.0;

/// "$" body "*hh\r\n" with the NMEA checksum (XOR of the body).
inline std::string checksummed(const char* body) {
  unsigned x = 0;
  for (const char* p = body; *p != '\0'; ++p) x ^= static_cast<unsigned char>(*p);
  char cs[4];
  std::snprintf(cs, sizeof cs, "%02X", x & 0xFFU);
  return std::string("$") + body + "*" + cs + "\r\n";
}

/// The bytes of kPairs "$PSXN,24 ... $PSXN,23 ..." pairs, 24 first (so each 23 carries the
/// rates of its own set, SerialMru's "24-then-23" case), built once.
class TelegramSet {
 public:
  TelegramSet() {
    constexpr double kTwoPi = 6.283185307179586;
    constexpr double kW = kTwoPi / (static_cast<double>(kPairs) * 0.02);  // oscillation [rad/s]
    for (std::size_t i = 0; i < kPairs; ++i) {
      const double ph = kTwoPi * static_cast<double>(i) / static_cast<double>(kPairs);
      const double roll = 2.0 * std::sin(ph), pitch = 1.5 * std::cos(ph), yaw = 3.0 * std::sin(ph + 0.5);
      char b[96];
      // Rates [deg/s]: the time derivatives of the angles [deg] (body ~ Euler rates at these angles).
      std::snprintf(b, sizeof b, "PSXN,24,%.2f,%.2f,%.2f,%.3f", 2.0 * kW * std::cos(ph), -1.5 * kW * std::sin(ph),
                    3.0 * kW * std::cos(ph + 0.5), 0.05 * std::cos(ph));
      std::string s = checksummed(b);
      std::snprintf(b, sizeof b, "PSXN,23,%.2f,%.2f,%.2f,%.3f", roll, pitch, kHeadingDeg + yaw, 0.1 * std::sin(ph));
      s += checksummed(b);
      offset_[i] = bytes_.size();
      bytes_ += s;
    }
    offset_[kPairs] = bytes_.size();
  }
  [[nodiscard]] const std::uint8_t* pair(std::size_t i) const {
    return reinterpret_cast<const std::uint8_t*>(bytes_.data()) + offset_[i % kPairs];
  }
  [[nodiscard]] std::size_t size(std::size_t i) const { return offset_[i % kPairs + 1] - offset_[i % kPairs]; }
  [[nodiscard]] const std::string& text() const { return bytes_; }

 private:
  std::string bytes_;
  std::array<std::size_t, kPairs + 1> offset_{};
};

/// The MRU side of the firmware without the tty: the bytes SerialMru::drain() would have
/// read go through the same push/pop loop as SerialMru::feed() into the parser and the
/// backend's own SampleAssembler (hal/linux_serial/sample_assembler.hpp: the 23/24
/// pairing), and read() is SerialMru::read()'s take() at the wake-up time.
class PairingMru final : public rov::hal::MotionSensor {
 public:
  /// SerialMruConfig's defaults: rate_max_age_ns 50 ms, max_sample_age_ns 100 ms.
  PairingMru() : assembler_(rov::hal::linux_serial::SampleAssemblerConfig{}) {}

  /// Bytes read at stamp_ns; also the service() time of the stale check (as SerialMru's
  /// wake-up stamp and now_ns of one service() call).
  void feed(const std::uint8_t* data, std::size_t n, std::int64_t stamp_ns) {
    last_now_ns_ = stamp_ns;
    std::size_t done = 0U;
    while (done < n) {
      done += parser_.push(data + done, n - done, stamp_ns);
      rov::mru::MruSample s;
      while (parser_.pop(&s)) assembler_.handle(s);
    }
  }

  rov::hal::Status read(rov::hal::MotionSample& out) override { return assembler_.take(out, last_now_ns_); }

  [[nodiscard]] std::uint64_t samples() const { return assembler_.counters().samples; }
  [[nodiscard]] std::uint64_t rates_attached() const { return assembler_.counters().rates_attached; }
  [[nodiscard]] const rov::mru::MruParser& parser() const { return parser_; }

 private:
  rov::mru::MruParser parser_{rov::mru::Protocol::kNmea};
  rov::hal::linux_serial::SampleAssembler assembler_;
  std::int64_t last_now_ns_ = 0;
};

/// Stands in for SocketCanIo: send() keeps the frame (the last kKeep) instead of writing it.
class SinkCanIo final : public rov::hal::linux_can::CanIo {
 public:
  static constexpr std::size_t kKeep = 4;
  rov::hal::linux_can::IoResult send(const rov::hal::linux_can::WireFrame& f) override {
    frames_[sent_ % kKeep] = f;
    ++sent_;
    return rov::hal::linux_can::IoResult::kOk;
  }
  rov::hal::linux_can::IoResult receive(rov::hal::linux_can::WireFrame&, std::int64_t&, std::uint32_t&) override {
    return rov::hal::linux_can::IoResult::kEmpty;
  }
  [[nodiscard]] int last_errno() const override { return 0; }
  [[nodiscard]] std::uint64_t sent() const { return sent_; }
  /// Frame number k (k > sent() - kKeep).
  [[nodiscard]] const rov::hal::linux_can::WireFrame& frame(std::uint64_t k) const { return frames_[k % kKeep]; }

 private:
  std::array<rov::hal::linux_can::WireFrame, kKeep> frames_{};
  std::uint64_t sent_ = 0;
};

/// A motion sensor that returns a given sample on every read (the step stage alone).
class ReplaySensor final : public rov::hal::MotionSensor {
 public:
  rov::hal::Status read(rov::hal::MotionSample& out) override {
    out = next;
    return rov::hal::Status::kOk;
  }
  rov::hal::MotionSample next{};
};

/// A thruster output that keeps the setpoints (the step stage alone).
class CaptureOutput final : public rov::hal::ThrusterOutput {
 public:
  explicit CaptureOutput(std::size_t n) : n_(n) {}
  rov::hal::Status write(const rov::hal::ThrusterSetpoints& sp) override {
    last = sp;
    return rov::hal::Status::kOk;
  }
  [[nodiscard]] std::size_t thruster_count() const override { return n_; }
  rov::hal::ThrusterSetpoints last{};

 private:
  std::size_t n_;
};

/// The bus configuration of firmware/src/main.cpp run(), from the firmware configuration.
inline rov::hal::linux_can::DroneCanBusConfig bus_config(const rov::fw::FirmwareConfig& cfg) {
  rov::hal::linux_can::DroneCanBusConfig bc;
  bc.interface_name = cfg.can_interface.c_str();
  bc.node_id = static_cast<std::uint8_t>(cfg.node_id);
  bc.raw_command_priority = static_cast<std::uint8_t>(cfg.command_priority);
  bc.thruster_count = cfg.vehicle.thrusters.size();
  bc.esc_timeout_ns = cfg.esc_timeout_ns;
  for (std::size_t j = 0; j < bc.thruster_count && j < bc.thrusters.size(); ++j) {
    bc.thrusters[j].esc_index = static_cast<std::uint8_t>(cfg.vehicle.thrusters[j].esc_index);
    bc.thrusters[j].curve = rov::config::thrust_curve(cfg.vehicle.thrusters[j]);
    bc.thrusters[j].reversed = cfg.vehicle.thrusters[j].reversed;
  }
  return bc;
}

/// The whole path, and the pieces each stage benchmark drives alone. Not copyable or movable
/// (the controller, Io and cycles hold pointers into it): make it with SamplePath::make().
class SamplePath {
 public:
  using Controller = rov::fw::FirmwareApp::Controller;
  using Io = rov::fw::FirmwareApp::Io;
  using Cycle = rov::fw::FirmwareApp::Cycle;

  /// Loads `config_path` (rov::fw::load_firmware_config) and builds everything as
  /// FirmwareApp's constructor + init() and main.cpp do. Null with `error` set on failure.
  static std::unique_ptr<SamplePath> make(const std::string& config_path, std::string& error) {
    auto cfg = std::make_unique<rov::fw::FirmwareConfig>();
    if (!rov::fw::load_firmware_config(config_path, *cfg, error)) return nullptr;
    std::unique_ptr<SamplePath> p(new SamplePath(std::move(cfg)));
    error = p->init();
    if (!error.empty()) return nullptr;
    return p;
  }

  SamplePath(const SamplePath&) = delete;
  SamplePath& operator=(const SamplePath&) = delete;

  // ---- the whole path, one control cycle per call ----

  /// Cycle k: the bytes of pair k % kPairs arrive at kStartNs + k * kPeriodNs, then one
  /// ControlCycle::run_once (read -> step -> allocate -> RawCommand frames to the sink).
  rov::hal::CycleReport cycle(std::uint64_t k) {
    const std::size_t i = static_cast<std::size_t>(k % kPairs);
    mru.feed(telegrams.pair(i), telegrams.size(i), stamp(k));
    return full.run_once(ref, dt_s, true);
  }

  // ---- the stages alone ----

  /// Stage 1: the pair's bytes through the parser and the pairing; true with `out` set when
  /// a sample came out (every call: one 23 per pair).
  bool parse_pair(std::uint64_t k, rov::hal::MotionSample& out) {
    const std::size_t i = static_cast<std::size_t>(k % kPairs);
    mru.feed(telegrams.pair(i), telegrams.size(i), stamp(k));
    return mru.read(out) == rov::hal::Status::kOk;
  }

  /// Stage 2: ControlCycle::run_once on a given sample (its stamp set to cycle k's) into
  /// CaptureOutput: measurement, controller step, allocation; no parsing, no encoding.
  rov::hal::CycleReport step_allocate(std::uint64_t k, const rov::hal::MotionSample& s) {
    replay.next = s;
    replay.next.stamp_ns = stamp(k);
    return step_only.run_once(ref, dt_s, true);
  }

  /// Stage 3: setpoints -> RawCommand frames into the sink (DroneCanThrusterBus::write).
  rov::hal::Status encode(const rov::hal::ThrusterSetpoints& sp) { return bus.write(sp); }

  static std::int64_t stamp(std::uint64_t k) { return kStartNs + static_cast<std::int64_t>(k) * kPeriodNs; }

  // Members are public for the benchmark's checks; construction order matters.
  std::unique_ptr<rov::fw::FirmwareConfig> cfg_owner;
  const rov::fw::FirmwareConfig& cfg;
  TelegramSet telegrams;
  rov::config::SixDofAllocator alloc;
  Controller ctrl;
  Io io;
  PairingMru mru;
  SinkCanIo can;
  rov::hal::linux_can::DroneCanThrusterBus bus;
  ReplaySensor replay;
  CaptureOutput capture;
  Cycle full;       ///< PairingMru -> controller -> bus (the firmware's cycle)
  Cycle step_only;  ///< ReplaySensor -> controller -> CaptureOutput
  Controller::Reference ref;
  double dt_s;

 private:
  explicit SamplePath(std::unique_ptr<rov::fw::FirmwareConfig> c)
      : cfg_owner(std::move(c)),
        cfg(*cfg_owner),
        ctrl(rov::config::SixDofModel{}, rov::core::AllocationSaturation<double, 8>(&alloc)),
        io(alloc, rov::fw::required_motion_mask(cfg.controller.dof_mask)),
        bus(bus_config(cfg), can),
        capture(cfg.vehicle.thrusters.size()),
        full(ctrl, io, mru, bus, 3),
        step_only(ctrl, io, replay, capture, 3),
        dt_s(1.0 / cfg.rate_hz) {
    // As FirmwareApp: RMA judges the controller's command plus the feed-forward wrench.
    ctrl.set_saturation(rov::core::AllocationSaturation<double, 8>(&alloc, &io.feedforward()));
  }

  /// FirmwareApp::init(): allocation over the configured DOFs, controller configuration;
  /// the reference holds level attitude at kHeadingDeg (STABILIZE, neutral sticks).
  std::string init() {
    const auto aerr = rov::config::make_allocator(cfg.vehicle, cfg.controller.dof_mask, 0U, alloc);
    if (aerr != rov::core::AllocationError::kOk) {
      return std::string("thruster allocation: ") + rov::core::to_string(aerr);
    }
    const auto cerr = ctrl.configure(rov::config::make_controller_config(cfg.controller, dt_s));
    if (cerr != rov::core::ConfigError::kOk) return std::string("controller: ") + rov::core::to_string(cerr);
    if (bus.open() != rov::hal::Status::kOk) return std::string("bus: ") + bus.error_text();
    ref.r.setZero();
    ref.r(5) = kHeadingDeg * rov::mru::kDegToRad;
    return {};
  }
};

}  // namespace rov::bench
