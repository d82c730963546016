// Byte-stream front end of the MRU telegram parsers: configured for one protocol (NMEA
// $PSXN or binary EM3000), it takes whatever the serial backend read and queues the
// decoded samples in a small fixed-size queue the caller polls. No heap, no callbacks,
// no OS calls; the caller owns the file descriptor and the time stamps.
//
// Typical use by a serial backend (after poll() and read() into `buf`, stamped `t_ns`):
//
//   std::size_t done = 0;
//   while (done < n) {
//     done += parser.push(buf + done, n - done, t_ns);
//     MruSample s;
//     while (parser.pop(&s)) { ... }
//   }
#pragma once

#include <array>
#include <cstddef>
#include <cstdint>

#include "rov/mru/em3000_parser.hpp"
#include "rov/mru/psxn_parser.hpp"
#include "rov/mru/types.hpp"

namespace rov::mru {

struct MruParserConfig {
  Protocol protocol = Protocol::kNmea;
  Em3000Config em3000{};
};

class MruParser {
 public:
  /// Samples held between push() and pop(). A $PSXN,23 + 24 pair fits twice.
  static constexpr std::size_t kQueueCapacity = 4;

  explicit MruParser(Protocol protocol) : MruParser(MruParserConfig{protocol, Em3000Config{}}) {}
  explicit MruParser(const MruParserConfig& config) : config_(config), em3000_(config.em3000) {}

  /// Parses up to n bytes that arrived at stamp_ns [ns]. Returns the number consumed: n,
  /// unless the output queue filled up, in which case the caller pops and pushes the
  /// rest (nothing is dropped or overwritten). data may be null only when n is 0.
  std::size_t push(const std::uint8_t* data, std::size_t n, std::int64_t stamp_ns);

  /// Takes the oldest queued sample. False when the queue is empty.
  bool pop(MruSample* out);

  [[nodiscard]] std::size_t pending() const { return count_; }
  [[nodiscard]] bool full() const { return count_ == kQueueCapacity; }

  /// Drops the queue and any partial telegram (and the NMEA qualities); keeps counters.
  void reset();
  void reset_counters();

  [[nodiscard]] Protocol protocol() const { return config_.protocol; }
  [[nodiscard]] const MruCounters& counters() const;
  [[nodiscard]] FrameError last_error() const;
  /// Qualities from the last $PSXN,20 (NMEA mode; all kUnreported otherwise).
  [[nodiscard]] const PsxnQuality& nmea_quality() const { return psxn_.quality(); }
  /// EM3000 mode: true while locked on the telegram boundaries.
  [[nodiscard]] bool em3000_locked() const { return em3000_.locked(); }

 private:
  MruParserConfig config_;
  PsxnParser psxn_{};
  Em3000Parser em3000_;
  std::array<MruSample, kQueueCapacity> queue_{};
  std::size_t head_ = 0U;
  std::size_t count_ = 0U;
};

}  // namespace rov::mru
