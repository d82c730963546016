// Linux serial backend of the motion sensor: a Kongsberg Seatex MRU on a tty (USB/RS-422
// adapter or a pseudo-terminal in the tests and the host-in-the-loop simulator), decoded
// by the pure parsers of hal/mru (hal/mru/PROTOCOL.md).
//
// Line discipline (hal/mru/PROTOCOL.md, "Line discipline"): open(O_RDWR | O_NOCTTY | O_NONBLOCK | O_CLOEXEC),
// cfmakeraw, CLOCAL | CREAD, the configured speed, tcsetattr, then a tcgetattr read-back
// check (tcsetattr reports success if any change applied), tcflush(TCIFLUSH). VMIN stays
// at cfmakeraw's 1 and VTIME at 0: with O_NONBLOCK an empty line then reads as EAGAIN,
// so a 0-byte read really means a hang-up (VMIN = 0 would make it mean "no data").
//
// Threading and timing: single-threaded. service(now_ns) is called on every wake-up of
// the loop (the firmware's mru trigger waits for fd() to be readable; the timer trigger
// calls it once per cycle), never blocks (poll with a 0 timeout), reads until EAGAIN (at most
// max_bytes_per_service), and feeds the bytes to rov::mru::MruParser. Every byte read in
// one service() call gets one stamp, CLOCK_MONOTONIC taken when poll() reported data
// ("wake-up"), so a stamp lags the last byte's arrival by at most the time since the
// previous service() call. now_ns must be CLOCK_MONOTONIC too: it drives the reopen
// backoff and the stale check of read().
//
// Errors: POLLHUP, POLLERR, POLLNVAL, a 0-byte read, EIO or any other read error close the
// device; service() reopens it once reopen_backoff_ns has passed since the failure, and
// again every backoff while the reopen fails (a USB adapter unplugged and replugged, a
// simulator restarted on the same symlink). A reopen resets the parser (a partial telegram
// from before the hang-up is never merged with new bytes), the yaw-rate estimator and
// the pending $PSXN,24. Nothing here throws; errors are Status values plus one line of
// text (last_error()).
//
// Samples (what read() returns):
//  - NMEA: a sample is emitted on each $PSXN,23 (attitude is what the controller needs).
//    It carries the rates of the most recent $PSXN,24 that (a) has not been attached to an
//    earlier 23 and (b) was stamped no more than rate_max_age_ns before the 23. So with
//    the usual 23-then-24 order the rates are one telegram period older than the angles;
//    with 24-then-23 they belong to the same set. A 24 never produces a sample by itself.
//  - EM3000: a sample per telegram; nu[5] from rov::mru::YawRateEstimator (the filtered
//    derivative of the heading: that is the Euler rate psi_dot, equal to the body rate r
//    only at zero roll and pitch); nu[3] and nu[4] are never valid.
//  - Mapping: eta[3..5] = roll, pitch, yaw [rad] (yaw wrapped to [-pi, pi), from the
//    parser), nu[3..5] = p, q, r [rad/s]. eta[0..2] and nu[0..2] are never set: the MRU
//    measures no position or linear velocity. Heave is a wave-band displacement, not the
//    NED z of eta[2] (which would need a depth sensor), so it is exposed separately by
//    heave(), never in eta. valid_mask has exactly the bits of fields present and valid.
//  - $PSXN,24 rates, frame: by default (RateFrame::kBody) taken as body-frame angular rates
//    p, q, r about the vessel axes (what a strapdown MRU's gyros measure once aligned),
//    and passed through. If the MRU is configured to output Euler-angle rates
//    (phi_dot, theta_dot, psi_dot), RateFrame::kEuler converts them to body rates with the
//    23's roll and pitch: p = phi_dot - sin(theta) psi_dot,
//    q = cos(phi) theta_dot + sin(phi) cos(theta) psi_dot,
//    r = -sin(phi) theta_dot + cos(phi) cos(theta) psi_dot (all three or none valid).
//    The two agree to first order in roll and pitch.
//  - read(): kOk once per new sample (the newest one: a sample not read before the next
//    one arrives is overwritten and counted); kNoData when nothing new, or when the new
//    sample is older than max_sample_age_ns at the last service() call (dropped,
//    counted); kInvalid when the newest telegram's status/quality flags say its attitude
//    must not be used: EM3000 status 0x9A..0xAF, or a $PSXN,20 roll/pitch or heading
//    quality of 2 in force for the 23 ("reduced", code 1 or 0x91..0x99, is still kOk;
//    a height quality of 2 only invalidates heave). kInvalid leaves `out` untouched, like
//    kNoData. kNotOpen: the device is closed and nothing new is pending.
//    A telegram with no valid attitude field at all (all empty or out of range) is not a
//    sample: counted as unusable, nothing published.
//
// The telegram -> sample rules above are implemented by the pure SampleAssembler
// (sample_assembler.hpp), which SerialMru feeds.
//
// Memory: every buffer is a member; service() and read() do not allocate.
#pragma once

#include <array>
#include <cstddef>
#include <cstdint>
#include <string>

#include "rov/hal/hal.hpp"
#include "rov/hal/linux_serial/sample_assembler.hpp"
#include "rov/mru/mru_parser.hpp"
#include "rov/mru/types.hpp"
#include "rov/mru/yaw_rate_estimator.hpp"

namespace rov::hal::linux_serial {

struct SerialMruConfig {
  std::string device_path;  ///< e.g. /dev/ttyUSB0 or a simulator's pty symlink
  /// Line speed [baud]: one of the termios table 4800, 9600, 19200, 38400, 57600, 115200,
  /// 230400, 460800, 500000, 576000, 921600. At 50 Hz EM3000 needs >= 9600, PSXN 23+24
  /// >= 57600 (not enforced: a slower rate just lowers the sample rate).
  std::uint32_t baud = 115200;
  rov::mru::Protocol protocol = rov::mru::Protocol::kNmea;
  rov::mru::Em3000Config em3000{};
  /// EM3000 yaw-rate estimator (time constant etc.). Unused for NMEA.
  rov::mru::YawRateEstimatorConfig yaw_rate{};
  RateFrame rate_frame = RateFrame::kBody;
  /// A $PSXN,24 is attached to a 23 only if stamped at most this long before it [ns].
  std::int64_t rate_max_age_ns = 50'000'000;
  /// Wait after a hang-up or failed open before the next open attempt [ns].
  std::int64_t reopen_backoff_ns = 500'000'000;
  /// read() drops a new sample older than this at the last service() call [ns]; 0 = off.
  std::int64_t max_sample_age_ns = 100'000'000;
  /// Upper bound on the bytes one service() call reads (a flooding writer cannot hold
  /// the loop); the rest is read on the next call.
  std::size_t max_bytes_per_service = 65536;
  /// Frozen-MRU detection (sample_assembler.hpp; hal/mru/freeze_monitor.hpp).
  rov::mru::FreezeMonitorConfig freeze{};
};

struct SerialMruCounters {
  std::uint64_t bytes = 0;                ///< bytes read from the device
  std::uint64_t read_calls = 0;           ///< read(2) calls that returned data
  std::uint64_t samples = 0;              ///< samples published (kOk or kInvalid candidates)
  std::uint64_t samples_invalid = 0;      ///< published samples marked invalid by status/quality
  std::uint64_t samples_unusable = 0;     ///< telegrams with no valid attitude field (not published)
  std::uint64_t samples_overwritten = 0;  ///< published samples replaced before read() took them
  std::uint64_t samples_stale = 0;        ///< samples read() dropped for max_sample_age_ns
  std::uint64_t rates_attached = 0;       ///< NMEA samples that got a $PSXN,24
  std::uint64_t samples_frozen = 0;       ///< samples refused (kInvalid) while the MRU is judged frozen
  std::uint64_t hangups = 0;              ///< POLLHUP/POLLERR/0-byte read/read error closes
  std::uint64_t open_failures = 0;        ///< failed open attempts (first open included)
  std::uint64_t reopens = 0;              ///< successful opens after a hang-up or failed open
  std::uint64_t drain_limit_hits = 0;     ///< service() calls that stopped at max_bytes_per_service
};

class SerialMru final : public rov::hal::MotionSensor {
 public:
  static constexpr std::size_t kReadChunk = 4096;
  static constexpr std::size_t kErrorTextSize = 192;

  explicit SerialMru(SerialMruConfig config);
  ~SerialMru() override;
  SerialMru(const SerialMru&) = delete;
  SerialMru& operator=(const SerialMru&) = delete;

  /// Validates the configuration and opens the device. kBadArgument: bad configuration
  /// (nothing will ever be opened); kIoError: the OS refused (service() keeps retrying
  /// every reopen_backoff_ns); kOk: open. last_error() says why in one line.
  rov::hal::Status open();
  /// Closes the device and stops the reopen attempts.
  void close();

  /// Once per loop cycle, never blocks. now_ns: CLOCK_MONOTONIC [ns].
  void service(std::int64_t now_ns);

  rov::hal::Status read(rov::hal::MotionSample& out) override;
  /// Telegrams arrive but the MRU is judged frozen (sample_assembler.hpp): read() gives kInvalid.
  [[nodiscard]] bool frozen() const override { return assembler_.frozen(); }
  [[nodiscard]] const rov::mru::FreezeMonitor& freeze_monitor() const { return assembler_.freeze_monitor(); }

  /// A sample published and not yet taken by read() (kOk or kInvalid): true and its stamp.
  /// The sensor-synchronous loop runs a cycle when this turns true.
  [[nodiscard]] bool pending_sample(std::int64_t& stamp_ns) const { return assembler_.pending(&stamp_ns); }

  /// Latest heave (and vertical velocity), whatever read() returned.
  [[nodiscard]] const HeaveSample& heave() const { return assembler_.heave(); }
  /// Decoded telegram behind the last published sample (qualities, raw EM3000 status).
  [[nodiscard]] const rov::mru::MruSample& last_telegram() const { return assembler_.last_telegram(); }

  [[nodiscard]] bool is_open() const { return fd_ >= 0; }
  /// The open file descriptor (-1 when closed), for a loop that wants to poll on it.
  [[nodiscard]] int fd() const { return fd_; }
  [[nodiscard]] const SerialMruCounters& counters() const { return counters_; }
  [[nodiscard]] const rov::mru::MruCounters& parser_counters() const { return parser_.counters(); }
  [[nodiscard]] const char* last_error() const { return error_.data(); }
  [[nodiscard]] const SerialMruConfig& config() const { return config_; }

  /// termios speed constant for a baud rate, or false when it is not in the table.
  [[nodiscard]] static bool speed_for_baud(std::uint32_t baud, unsigned int* speed);
  /// Checks a configuration; on failure writes one line into err (size n) and returns false.
  [[nodiscard]] static bool validate(const SerialMruConfig& config, char* err, std::size_t n);

 private:
  rov::hal::Status open_device();
  void close_device();
  void hang_up(std::int64_t now_ns);
  /// Reads until EAGAIN or the byte budget. False: hang-up / read error.
  bool drain(std::int64_t stamp_ns);
  void feed(const std::uint8_t* data, std::size_t n, std::int64_t stamp_ns);
  void sync_counters();
  void set_error(const char* what, int err);

  SerialMruConfig config_;
  bool config_ok_ = false;
  unsigned int speed_ = 0U;  ///< termios speed_t of config_.baud
  bool started_ = false;     ///< open() was called (and close() was not)
  bool retry_scheduled_ = false;
  std::int64_t next_open_ns_ = 0;
  std::int64_t last_now_ns_ = 0;
  int fd_ = -1;

  rov::mru::MruParser parser_;
  SampleAssembler assembler_;  ///< telegrams -> samples (the pure part)

  SerialMruCounters counters_{};
  std::array<std::uint8_t, kReadChunk> buf_{};
  std::array<char, kErrorTextSize> error_{};
};

}  // namespace rov::hal::linux_serial
