// Streaming parser for the binary EM Attitude 3000 telegram (PROTOCOL.md, "EM Attitude 3000
// binary telegram"):
//
//   byte 0    sensor status: 0x00 or 0x90 valid, 0x91..0x99 reduced accuracy,
//             0x9A..0x9F invalid, 0xA0..0xAF sensor error
//   byte 1    sync, always 0x90
//   byte 2-3  roll,    int16 little-endian, 0.01 deg, positive port side up
//   byte 4-5  pitch,   int16 little-endian, 0.01 deg, positive bow up
//   byte 6-7  heave,   int16 little-endian, cm, positive UP (negated: output is down)
//   byte 8-9  heading, uint16 little-endian, 0.01 deg, 0..35999
//
// There is no checksum, so framing rests on the header (a status byte from the list
// above followed by 0x90). Synchronisation, as the spec asks: a telegram is accepted when
// out of lock only if another candidate header follows exactly 10 bytes later. Once
// locked, each telegram is decoded as soon as its 10 bytes are in, provided it starts
// with a valid header; a missing header drops the lock (sync_losses) and the search
// restarts at the next byte. With Em3000Config::confirm_every_frame every telegram waits
// for the next header (one telegram period of latency, but a telegram corrupted by an
// inserted byte is never decoded).
//
// Range checks reject the whole telegram (out_of_range), drop the lock and restart the
// search at its second byte, since without a checksum a wild value more likely means
// misframing: |roll| > 180 deg, |pitch| > 90 deg, |heave| > 100 m, heading > 35999. Bytes
// skipped by that new search (including the rejected telegram's) count as garbage_bytes.
//
// Known ambiguity (no checksum): with constant data, a byte pattern that repeats every
// 10 bytes forms a second consistent framing. The common case, a heading high byte of 0
// (heading < 2.56 deg) followed by the real "90 90" header, looks like a "00 90" header
// one byte early; when out of lock the later "90 90" framing is preferred if it is also
// confirmed and in range. Rarer self-consistent patterns can still lock wrongly until the
// data changes and a range check or a missing header breaks the false lock.
//
// Invalid-status and sensor-error telegrams are emitted with no valid field (valid_mask 0)
// and counted, so the caller can report "invalid" rather than "no data"; their payload is
// not range checked.
#pragma once

#include <array>
#include <cstddef>
#include <cstdint>

#include "rov/mru/types.hpp"

namespace rov::mru {

struct Em3000Config {
  /// true: decode a telegram only once the next header has been seen 10 bytes later.
  bool confirm_every_frame = false;
};

class Em3000Parser {
 public:
  static constexpr std::size_t kFrameSize = 10;
  static constexpr std::uint8_t kSync = 0x90;

  explicit Em3000Parser(Em3000Config config = {}) : config_(config) {}

  /// Feeds one byte received at stamp_ns. Returns true when a telegram was decoded into
  /// *out (stamped with the stamp of the telegram's last byte).
  bool feed(std::uint8_t byte, std::int64_t stamp_ns, MruSample* out);

  /// Forgets any partial telegram and the lock; keeps the counters.
  void reset();
  void reset_counters() { counters_ = MruCounters{}; }

  [[nodiscard]] bool locked() const { return locked_; }
  [[nodiscard]] const MruCounters& counters() const { return counters_; }
  [[nodiscard]] FrameError last_error() const { return last_error_; }
  [[nodiscard]] const Em3000Config& config() const { return config_; }

  /// True for the status bytes the spec lists (0x00, 0x90..0xAF).
  [[nodiscard]] static constexpr bool is_status(std::uint8_t b) { return b == 0x00U || (b >= 0x90U && b <= 0xAFU); }
  [[nodiscard]] static constexpr bool is_header(std::uint8_t status, std::uint8_t sync) {
    return is_status(status) && sync == kSync;
  }

 private:
  bool hunt(MruSample* out);
  /// Decodes the telegram at f (10 bytes) stamped stamp_ns. False when out of range.
  bool decode(const std::uint8_t* f, std::int64_t stamp_ns, MruSample* out);
  /// True when all four values of the telegram at f are within range.
  static bool plausible(const std::uint8_t* f);
  void drop_front(std::size_t n);

  Em3000Config config_;
  // One telegram, the next header and one more byte (tie-break), with each byte's stamp.
  std::array<std::uint8_t, kFrameSize + 3> buf_{};
  std::array<std::int64_t, kFrameSize + 3> stamps_{};
  std::size_t len_ = 0U;
  bool locked_ = false;
  MruCounters counters_{};
  FrameError last_error_ = FrameError::kNone;
};

}  // namespace rov::mru
