// Linux side of the Water Linked DVL A50 (facts: hal/dvl/PROTOCOL.md): the connection
// supervision shared by the TCP backend (a50_tcp_dvl.hpp) and the serial one
// (a50_serial_dvl.hpp), around the pure decoder of hal/dvl (rov::dvl::Decoder).
//
// States: stopped (before open() / after close()), waiting (back-off until the next
// attempt), connecting (TCP connect in progress), connected.
//  - open() validates the configuration; the first attempt is made by the next service().
//  - A failed attempt, a peer that closes (EOF, tty hang-up), a read error or a receive
//    timeout closes the descriptor and schedules the next attempt after the back-off:
//    initial, doubling per consecutive failure up to the cap (0.5 s -> 8 s by default).
//    A connection that delivers a report resets the back-off.
//  - Receive timeout: no report (a velocity or position report accepted by the decoder,
//    valid or not) for receive_timeout_ns while connected -> counted, dropped, reconnect.
//    Bytes that never make a report (garbage, a 1 MB line) do not keep a link alive.
//    The BlueOS DVL extension uses 3 s (core/NAVIGATION.md, "ArduSub and BlueOS", [BDVL]).
//  - A reconnect resets the decoder (partial line dropped, time estimates restarted);
//    samples not yet read survive.
//
// Timing: single-threaded; service(now_ns) never blocks (poll with timeout 0, non-blocking
// reads), reads at most max_bytes_per_service bytes (the rest stays in the kernel for the
// next call) and uses now_ns (CLOCK_MONOTONIC, the loop clock) for the back-off, the
// timeouts and as the receive time of every byte it reads (the DVL's own stamps are mapped
// onto it by rov::dvl::TimeMapper). Nothing throws; errors are counters plus one line of
// text (last_error()). service() and read_*() do not allocate.
#pragma once

#include <array>
#include <cstddef>
#include <cstdint>

#include "rov/dvl/backoff.hpp"
#include "rov/dvl/decoder.hpp"
#include "rov/hal/nav_sensors.hpp"

namespace rov::hal::linux_tcp {

struct LinkConfig {
  std::int64_t connect_timeout_ns = 2'000'000'000LL;  ///< TCP connect must complete within [ns]
  rov::dvl::BackoffConfig backoff{};                  ///< reconnect back-off (0.5 s doubling to 8 s)
  std::int64_t receive_timeout_ns = 3'000'000'000LL;  ///< no report for this long -> reconnect [ns]
  std::size_t max_bytes_per_service = 16384;          ///< read budget of one service() call [bytes]
};

struct LinkCounters {
  std::uint64_t connect_attempts = 0;  ///< connect() / open() calls
  std::uint64_t connects = 0;          ///< connections established / devices opened
  std::uint64_t connect_failures = 0;  ///< refused, unreachable, open or tty setup errors
  std::uint64_t connect_timeouts = 0;  ///< TCP connect not done within connect_timeout_ns
  std::uint64_t disconnects = 0;       ///< the peer closed (EOF) / tty hang-up
  std::uint64_t read_errors = 0;       ///< read errors (ECONNRESET, EIO, ...)
  std::uint64_t receive_timeouts = 0;  ///< no report for receive_timeout_ns while connected
  std::uint64_t bytes = 0;             ///< bytes read
  std::uint64_t read_calls = 0;        ///< read(2) calls that returned data
  std::uint64_t budget_hits = 0;       ///< service() calls that stopped at max_bytes_per_service
};

enum class LinkState : std::uint8_t { kStopped, kWaiting, kConnecting, kConnected };

class StreamDvl : public rov::hal::Dvl {
 public:
  static constexpr std::size_t kReadChunk = 4096;
  static constexpr std::size_t kErrorTextSize = 192;

  ~StreamDvl() override;
  StreamDvl(const StreamDvl&) = delete;
  StreamDvl& operator=(const StreamDvl&) = delete;

  /// Validates the configuration and arms the link (the first attempt is made by the next
  /// service()). kBadArgument: unusable configuration, see last_error(); kOk otherwise.
  rov::hal::Status open();
  /// Closes the descriptor and stops reconnecting.
  void close();

  void service(std::int64_t now_ns) override;
  /// kOk / kInvalid (filled) / kNoData; kNotOpen when nothing is pending and the link is down.
  rov::hal::Status read_velocity(rov::hal::DvlVelocitySample& out) override;
  rov::hal::Status read_position(rov::hal::DvlPositionSample& out) override;

  [[nodiscard]] LinkState state() const { return state_; }
  [[nodiscard]] bool is_connected() const { return state_ == LinkState::kConnected; }
  /// The descriptor (-1 when none), for a loop that polls on it.
  [[nodiscard]] int fd() const { return fd_; }
  /// When the next attempt is due (state kWaiting) [ns].
  [[nodiscard]] std::int64_t next_attempt_ns() const { return next_attempt_ns_; }
  [[nodiscard]] const LinkCounters& counters() const { return counters_; }
  [[nodiscard]] rov::dvl::DecoderCounters decoder_counters() const { return decoder_.counters(); }
  [[nodiscard]] const char* last_error() const { return error_.data(); }

 protected:
  enum class Attempt : std::uint8_t { kDone, kInProgress, kFailed };

  StreamDvl(const LinkConfig& link, const rov::dvl::DecoderConfig& decoder);

  /// Checks the endpoint (address, device); false with one line in err.
  virtual bool validate_endpoint(char* err, std::size_t n) const = 0;
  /// Starts a connection: on kDone/kInProgress *fd is the new descriptor; on kFailed
  /// nothing is left open and last_error() says why.
  virtual Attempt start_attempt(int* fd) = 0;
  /// Completion of an attempt that returned kInProgress, once poll() reported POLLOUT.
  virtual Attempt finish_attempt(int fd) = 0;
  /// e.g. "DVL tcp 192.168.194.95:16171".
  virtual const char* name() const = 0;

  void set_error(const char* what, int err);
  void set_error_text(const char* text);
  std::array<char, kErrorTextSize> error_{};

 private:
  enum class Drain : std::uint8_t { kOk, kEof, kError };
  void attempt(std::int64_t now_ns);
  void connected(std::int64_t now_ns);
  void drop(std::int64_t now_ns);
  void close_fd();
  Drain drain(std::int64_t now_ns);

  LinkConfig link_;
  rov::dvl::Decoder decoder_;
  rov::dvl::ReconnectBackoff backoff_;
  LinkState state_ = LinkState::kStopped;
  int fd_ = -1;
  std::int64_t next_attempt_ns_ = 0;
  std::int64_t attempt_started_ns_ = 0;
  std::int64_t last_report_ns_ = 0;
  std::uint64_t reports_seen_ = 0;
  bool delivered_ = false;  ///< this connection produced a report
  LinkCounters counters_{};
  std::array<std::uint8_t, kReadChunk> buf_{};
};

}  // namespace rov::hal::linux_tcp
