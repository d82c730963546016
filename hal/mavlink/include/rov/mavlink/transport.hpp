// The operator link's datagram transport, as the link glue (firmware/src/operator_link.*)
// sees it: hal/linux_udp implements it with a UDP socket, the unit tests with a fake. No OS
// header here.
#pragma once

#include <cstddef>
#include <cstdint>

namespace rov::mavlink {

/// A peer's address, opaque to the link (the UDP transport keeps a sockaddr_in/_in6 in it).
struct PeerAddress {
  std::uint8_t bytes[28] = {};
  std::uint8_t len = 0;  ///< 0: none
};

/// One received datagram, valid until the next receive_batch().
struct Datagram {
  const std::uint8_t* data = nullptr;
  std::size_t len = 0;  ///< > kMaxDatagramBytes when the datagram was larger than the buffer
  PeerAddress from;
};

class DatagramTransport {
 public:
  virtual ~DatagramTransport() = default;

  /// Takes the datagrams waiting now, at most the transport's per-cycle budget (the rest stay
  /// queued for the next cycle). Never blocks. Returns how many; datagram(i) gives them.
  virtual std::size_t receive_batch() = 0;
  [[nodiscard]] virtual const Datagram& datagram(std::size_t i) const = 0;

  /// Sends one datagram to the topside (the fixed endpoint, or the GCS's address once known).
  /// Never blocks. False when not sent (no peer yet, socket buffer full, error: the transport
  /// counts which).
  virtual bool send(const std::uint8_t* data, std::size_t n) = 0;
  /// True when send() has somewhere to send to.
  [[nodiscard]] virtual bool has_peer() const = 0;
  /// An accepted GCS HEARTBEAT came from `from`: replies and streams go there from now on
  /// (unless a fixed topside endpoint is configured).
  virtual void set_gcs_peer(const PeerAddress& from) = 0;
};

}  // namespace rov::mavlink
