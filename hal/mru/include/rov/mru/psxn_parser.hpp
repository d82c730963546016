// Streaming parser for the Kongsberg Seatex NMEA proprietary sentences (PROTOCOL.md, "NMEA
// sentences ($PSXN)"):
//
//   $PSXN,20,horiz_qual,height_qual,heading_qual,roll_pitch_qual*hh   codes 0/1/2
//   $PSXN,23,roll,pitch,heading,heave*hh                  deg, deg, deg [0,360), m down
//   $PSXN,24,roll_rate,pitch_rate,yaw_rate,vertical_velocity*hh          deg/s, m/s down
//
// Framing: a sentence starts at '$' and ends at CR or LF (CR LF, CR or LF alone are all
// accepted). NMEA 0183 limits a sentence to 82 characters including '$' and CR LF, so at
// most 79 characters may follow the '$'; longer ones are dropped and counted. The
// checksum is mandatory: '*' and two hex digits (either case), XOR of the characters
// between '$' and '*'.
//
// Fields: an empty or missing field is not valid (no error counted); a field that is not
// a number is not valid (bad_fields); a value outside the documented range is not valid
// (out_of_range). Other fields of the same sentence are still used. Extra fields past the
// fourth are ignored (NMEA practice for forward compatibility).
//
// Quality: the last $PSXN,20 applies to every following 23/24 sample until the next 20:
// roll/pitch and their rates use roll_pitch_qual, heading and yaw rate use heading_qual,
// heave and vertical velocity use height_qual. Code 2 (invalid) clears the field's valid
// bit; code 1 keeps it with Quality::kReduced. Until a 20 arrives, kUnreported.
//
// Pure and allocation-free: one fixed 79-byte buffer, no OS calls.
#pragma once

#include <array>
#include <cstddef>
#include <cstdint>

#include "rov/mru/types.hpp"

namespace rov::mru {

/// Qualities of the last $PSXN,20 sentence.
struct PsxnQuality {
  Quality horizontal = Quality::kUnreported;  ///< horizontal position and velocity
  Quality height = Quality::kUnreported;      ///< height (heave) and vertical velocity
  Quality heading = Quality::kUnreported;     ///< heading (and yaw rate)
  Quality roll_pitch = Quality::kUnreported;  ///< roll and pitch (and their rates)
};

class PsxnParser {
 public:
  /// NMEA 0183 maximum sentence length, including '$' and CR LF.
  static constexpr std::size_t kMaxSentenceLength = 82;
  /// Characters allowed between '$' and the line end.
  static constexpr std::size_t kMaxBodyLength = kMaxSentenceLength - 3;

  /// Feeds one byte received at stamp_ns. Returns true when it completed a 23 or 24
  /// sentence; *out then holds the sample (stamped with stamp_ns).
  bool feed(std::uint8_t byte, std::int64_t stamp_ns, MruSample* out);

  /// Forgets any partial sentence and the $PSXN,20 qualities; keeps the counters.
  void reset();
  void reset_counters() { counters_ = MruCounters{}; }

  [[nodiscard]] const MruCounters& counters() const { return counters_; }
  /// Outcome of the last complete sentence (or sentence candidate).
  [[nodiscard]] FrameError last_error() const { return last_error_; }
  [[nodiscard]] const PsxnQuality& quality() const { return quality_; }

 private:
  enum class State : std::uint8_t { kIdle, kBody, kDiscard };

  void start_sentence();
  bool finish_sentence(std::int64_t stamp_ns, MruSample* out);
  void handle_quality(const char* const* begins, const char* const* ends, std::size_t count);
  bool handle_data(bool rates, const char* const* begins, const char* const* ends, std::size_t count,
                   std::int64_t stamp_ns, MruSample* out);

  State state_ = State::kIdle;
  std::array<char, kMaxBodyLength> body_{};
  std::size_t len_ = 0U;
  PsxnQuality quality_{};
  MruCounters counters_{};
  FrameError last_error_ = FrameError::kNone;
};

}  // namespace rov::mru
