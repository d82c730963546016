// The byte stream of a Water Linked DVL A50 -> HAL samples: line framing, the JSON (TCP)
// or serial (wrz/wrp) parser, value validation, the mounting rotation into body axes and
// the DVL-clock -> loop-clock mapping. What a backend (hal/linux_tcp) feeds its bytes to.
//
//   decoder.push(bytes, n, receive_ns);     // receive_ns: loop clock when they were read
//   rov::hal::DvlVelocitySample v;
//   if (decoder.take_velocity(v) == rov::hal::Status::kOk) { ... }
//
// Velocity sample (rov/hal/nav_sensors.hpp): v and covariance rotated by the mounting
// (mounting.hpp; no lever arm); fom; altitude when valid, -1 otherwise (velocity_valid
// covers the altitude, PROTOCOL.md "Velocity-and-transducer report"); status; valid =
// velocity_valid; stamp = time_of_validity mapped onto the loop clock with
// time_of_transmission (time_mapper.hpp).
// Position sample: x, y, z and std as sent (the DVL's reset frame), roll/pitch/yaw in
// rad, ok = status 0, stamp = ts mapped by a second TimeMapper (no send stamp: the
// minimum of receive - ts).
// take_*() hand over the newest sample once (kOk; kInvalid for a velocity report with
// velocity_valid false, filled) or kNoData; a sample replaced before it was taken is
// counted as overwritten.
//
// Memory: the line buffer (kLineCapacity) and everything else are members; nothing
// allocates, nothing throws, no OS header.
#pragma once

#include <array>
#include <cstddef>
#include <cstdint>

#include "rov/dvl/json_parser.hpp"
#include "rov/dvl/line_framer.hpp"
#include "rov/dvl/mounting.hpp"
#include "rov/dvl/serial_parser.hpp"
#include "rov/dvl/time_mapper.hpp"
#include "rov/dvl/types.hpp"
#include "rov/dvl/validation.hpp"
#include "rov/hal/nav_sensors.hpp"

namespace rov::dvl {

enum class Protocol : std::uint8_t {
  kJson = 0,    ///< TCP port 16171, JSON lines
  kSerial = 1,  ///< UART, wrz/wrp sentences
};

struct DecoderConfig {
  Protocol protocol = Protocol::kJson;
  MountingRpyDeg mounting{};
  ValidationLimits limits{};
  TimeMapperConfig time{};
};

struct DecoderCounters {
  LineFramerCounters framer{};
  std::uint64_t velocity_reports = 0;      ///< published, valid
  std::uint64_t velocity_invalid = 0;      ///< published, velocity_valid false
  std::uint64_t position_reports = 0;      ///< published
  std::uint64_t water_track_reports = 0;   ///< "velocity_water", not used
  std::uint64_t transducer_reports = 0;    ///< serial wru, not used
  std::uint64_t deprecated_reports = 0;    ///< serial wrx, not used
  std::uint64_t other_messages = 0;        ///< other JSON types / other serial sentences
  std::uint64_t velocity_overwritten = 0;  ///< replaced before take_velocity()
  std::uint64_t position_overwritten = 0;
  RejectCounters rejected{};  ///< by reason
  TimeMapperCounters velocity_time{};
  TimeMapperCounters position_time{};
};

class Decoder {
 public:
  /// Longest line + 1. An A50 velocity report with four transducers is under 1 KiB.
  static constexpr std::size_t kLineCapacity = 4096;

  Decoder() : Decoder(DecoderConfig{}) {}
  explicit Decoder(const DecoderConfig& config);
  Decoder(const Decoder&) = delete;
  Decoder& operator=(const Decoder&) = delete;

  /// Checks a configuration; false with *why (static text) when it is unusable.
  [[nodiscard]] static bool validate(const DecoderConfig& c, const char** why);
  /// False when the constructor's configuration was unusable (then nothing is decoded).
  [[nodiscard]] bool config_ok() const { return config_ok_; }

  /// Bytes read at receive_ns (loop clock [ns]). Handles every line they complete.
  void push(const std::uint8_t* data, std::size_t n, std::int64_t receive_ns);
  /// Drops a partial line and the time estimates (after a reconnect); keeps samples and counters.
  void reset();

  rov::hal::Status take_velocity(rov::hal::DvlVelocitySample& out);
  rov::hal::Status take_position(rov::hal::DvlPositionSample& out);
  [[nodiscard]] bool velocity_pending() const { return velocity_pending_; }
  [[nodiscard]] bool position_pending() const { return position_pending_; }

  /// Reports published so far (velocity, valid or not, and position): a link that carries
  /// none is not delivering, whatever bytes it carries.
  [[nodiscard]] std::uint64_t reports() const {
    return counters_.velocity_reports + counters_.velocity_invalid + counters_.position_reports;
  }
  [[nodiscard]] DecoderCounters counters() const;
  [[nodiscard]] const DecoderConfig& config() const { return config_; }
  [[nodiscard]] const MountingRotation& mounting() const { return mounting_; }

 private:
  void handle_line(std::int64_t receive_ns);
  void publish_velocity(const VelocityReport& r, std::int64_t receive_ns);
  void publish_position(const PositionReport& r, std::int64_t receive_ns);

  DecoderConfig config_;
  bool config_ok_ = false;
  MountingRotation mounting_;
  TimeMapper velocity_time_;
  TimeMapper position_time_;
  std::array<char, kLineCapacity> line_buf_{};
  LineFramer framer_;
  DecoderCounters counters_{};

  rov::hal::DvlVelocitySample velocity_{};
  bool velocity_pending_ = false;
  rov::hal::DvlPositionSample position_{};
  bool position_pending_ = false;
};

}  // namespace rov::dvl
