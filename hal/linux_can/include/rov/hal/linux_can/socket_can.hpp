// A non-blocking Linux SocketCAN CAN_RAW socket (Linux Documentation/networking/can.rst; SOCKETCAN.md,
// "Opening a CAN_RAW socket", "Time stamps and drop counts"): socket(PF_CAN, SOCK_RAW | SOCK_NONBLOCK |
// SOCK_CLOEXEC, CAN_RAW), SIOCGIFINDEX, bind, CAN_RAW_FILTER, CAN_RAW_ERR_FILTER, SO_RXQ_OVFL. Receive
// time stamps are CLOCK_MONOTONIC read right after recvmsg() (SO_TIMESTAMP would be CLOCK_REALTIME,
// useless for liveness across clock steps).
#pragma once

#include <cstddef>
#include <cstdint>

#include "rov/hal/hal.hpp"
#include "rov/hal/linux_can/can_io.hpp"

namespace rov::hal::linux_can {

/// One CAN_RAW_FILTER entry: a frame passes when (rx_id & mask) == (id & mask); both words carry
/// the kWire*Flag bits like struct can_filter.
struct RxFilter {
  std::uint32_t id = 0;
  std::uint32_t mask = 0;
};

inline constexpr std::size_t kMaxRxFilters = 8;
inline constexpr std::size_t kErrorTextSize = 128;

class SocketCanIo final : public CanIo {
 public:
  SocketCanIo() = default;
  ~SocketCanIo() override { close(); }
  SocketCanIo(const SocketCanIo&) = delete;
  SocketCanIo& operator=(const SocketCanIo&) = delete;

  /// Opens and binds the socket to `ifname`, accepting only the `n_filters` (<= kMaxRxFilters) data
  /// frame filters and the error classes of `err_mask` (CAN_ERR_* bits). On failure returns kNotOpen
  /// (or kBadArgument for a bad name / filter count), closes the socket, and error_text() says why in
  /// one line, e.g. "socket(PF_CAN): Address family not supported by protocol (kernel has no CAN)".
  Status open(const char* ifname, const RxFilter* filters, std::size_t n_filters, std::uint32_t err_mask);
  void close();
  [[nodiscard]] bool is_open() const { return fd_ >= 0; }
  [[nodiscard]] const char* error_text() const { return error_text_; }
  [[nodiscard]] int fd() const { return fd_; }

  IoResult send(const WireFrame& frame) override;
  /// One sendmmsg() for up to kMaxBatch frames (a RawCommand transfer is up to 3 frames): the
  /// sample -> command path makes one system call for the command instead of one per frame. If
  /// the kernel takes only part, the rest goes frame by frame from the first one refused, so
  /// the result and the counts are those of send() in a loop.
  IoResult send_batch(const WireFrame* frames, std::size_t n, std::size_t& sent) override;
  static constexpr std::size_t kMaxBatch = 8;
  IoResult receive(WireFrame& frame, std::int64_t& stamp_ns, std::uint32_t& kernel_drops) override;
  [[nodiscard]] int last_errno() const override { return last_errno_; }

 private:
  Status fail(Status s, const char* what, int err);

  int fd_ = -1;
  int last_errno_ = 0;
  char error_text_[kErrorTextSize] = {};
};

}  // namespace rov::hal::linux_can
