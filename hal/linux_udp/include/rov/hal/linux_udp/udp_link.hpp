// The operator link's UDP socket (Linux): socket(AF_INET or AF_INET6, SOCK_DGRAM | SOCK_NONBLOCK
// | SOCK_CLOEXEC), bound to the configured address and port (BlueOS's "GCS Server Link" is
// 0.0.0.0:14550). receive_batch() takes at most `rx_budget` (<= kMaxRxBudget) datagrams with one
// recvmmsg(MSG_DONTWAIT) call; the operator link calls it a bounded number of times a cycle
// ([mavlink] rx_budget datagrams in all), what is left stays in the kernel queue for the next
// cycle, so a flood costs a bounded amount of work per cycle and never stalls the loop (the
// kernel drops what overflows SO_RCVBUF, counted through SO_RXQ_OVFL). SO_RCVBUF is asked
// large (1 MiB, capped by net.core.rmem_max) so that a flood is drained rather than dropped
// in front of the ground station's own packets. sendto(MSG_DONTWAIT) never
// blocks: EAGAIN/ENOBUFS are counted and the datagram dropped.
//
// Where replies and streams go: the fixed `topside` endpoint when configured ("IP:PORT", e.g.
// BlueOS's "GCS Client Link" 192.168.2.1:14550), else the address of the last accepted GCS
// HEARTBEAT (set_gcs_peer), else nowhere (send() returns false, counted in tx_no_peer).
// Errors are values: open() returns a Status and error_text() one line.
#pragma once

#include <cstddef>
#include <cstdint>

#include "rov/hal/hal.hpp"
#include "rov/mavlink/receiver.hpp"
#include "rov/mavlink/transport.hpp"

namespace rov::hal::linux_udp {

inline constexpr std::size_t kMaxRxBudget = 64;
inline constexpr std::size_t kErrorTextSize = 160;

struct UdpLinkConfig {
  const char* bind_address = "0.0.0.0";  ///< numeric IPv4 or IPv6 address
  std::uint16_t port = 14550;
  const char* topside = "";    ///< "" or "IPv4:PORT" / "[IPv6]:PORT": fixed destination
  std::size_t rx_budget = 32;  ///< datagrams per receive_batch(), 1..kMaxRxBudget
  int rcvbuf_bytes = 1 << 20;  ///< SO_RCVBUF asked (the kernel caps it at rmem_max, then doubles it)
};

struct UdpCounters {
  std::uint64_t rx_datagrams = 0;
  std::uint64_t rx_oversize = 0;        ///< larger than the buffer (reported as oversize to the receiver)
  std::uint64_t rx_kernel_dropped = 0;  ///< dropped by the kernel, socket buffer full (SO_RXQ_OVFL)
  std::uint64_t rx_budget_full = 0;     ///< batches that used the whole budget (more may be waiting)
  std::uint64_t rx_errors = 0;
  std::uint64_t tx_datagrams = 0;
  std::uint64_t tx_bytes = 0;
  std::uint64_t tx_eagain = 0;  ///< EAGAIN / ENOBUFS: dropped, never waited for
  std::uint64_t tx_errors = 0;  ///< other sendto errors (e.g. EPERM from IPAddressDeny=)
  std::uint64_t tx_no_peer = 0;
  std::uint64_t peer_changes = 0;
};

/// Parses "IPv4:PORT" or "[IPv6]:PORT" into `out` (a sockaddr_in / sockaddr_in6). False when malformed.
bool parse_endpoint(const char* text, rov::mavlink::PeerAddress& out);
/// "a.b.c.d:port" / "[v6]:port" of an address (for messages); "none" when empty.
void format_endpoint(const rov::mavlink::PeerAddress& a, char* out, std::size_t n);

class UdpLink final : public rov::mavlink::DatagramTransport {
 public:
  explicit UdpLink(const UdpLinkConfig& cfg);
  ~UdpLink() override { close(); }
  UdpLink(const UdpLink&) = delete;
  UdpLink& operator=(const UdpLink&) = delete;

  /// Opens and binds. kBadArgument for a malformed address, topside or budget; kNotOpen when
  /// the socket cannot be made or bound. error_text() then says why in one line, e.g.
  /// "bind 0.0.0.0:14550: Address already in use".
  Status open();
  void close();
  [[nodiscard]] bool is_open() const { return fd_ >= 0; }
  [[nodiscard]] const char* error_text() const { return error_text_; }
  [[nodiscard]] const UdpCounters& counters() const { return counters_; }
  /// The port actually bound (useful with port 0 in tests).
  [[nodiscard]] std::uint16_t bound_port() const { return bound_port_; }
  [[nodiscard]] const rov::mavlink::PeerAddress& peer() const { return peer_; }

  std::size_t receive_batch() override;
  [[nodiscard]] const rov::mavlink::Datagram& datagram(std::size_t i) const override { return dgrams_[i]; }
  bool send(const std::uint8_t* data, std::size_t n) override;
  [[nodiscard]] bool has_peer() const override { return peer_.len != 0; }
  void set_gcs_peer(const rov::mavlink::PeerAddress& from) override;

 private:
  Status fail(Status s, const char* what, int err);

  static constexpr std::size_t kBufBytes = rov::mavlink::kMaxDatagramBytes + 1;  // +1: detects larger ones
  UdpLinkConfig cfg_;
  int fd_ = -1;
  bool fixed_peer_ = false;
  std::uint16_t bound_port_ = 0;
  rov::mavlink::PeerAddress peer_;
  UdpCounters counters_;
  std::uint32_t last_ovfl_ = 0;
  bool ovfl_seen_ = false;
  char error_text_[kErrorTextSize] = {};
  rov::mavlink::Datagram dgrams_[kMaxRxBudget];
  std::uint8_t bufs_[kMaxRxBudget][kBufBytes] = {};
  std::uint8_t names_[kMaxRxBudget][28] = {};
  alignas(8) std::uint8_t ctrl_[kMaxRxBudget][64] = {};
};

}  // namespace rov::hal::linux_udp
