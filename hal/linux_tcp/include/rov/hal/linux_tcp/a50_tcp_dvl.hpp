// Water Linked DVL A50 over Ethernet: a non-blocking TCP client of the DVL's JSON server
// (port 16171, one JSON message per line; hal/dvl/PROTOCOL.md, "Network", [WLJ]).
//
// Connect: socket(SOCK_STREAM | SOCK_NONBLOCK | SOCK_CLOEXEC), connect() -> EINPROGRESS,
// completion seen by poll(POLLOUT, 0) in a later service() and checked with
// getsockopt(SO_ERROR); not done within connect_timeout_ns -> counted, retried after the
// back-off. Nothing is ever sent (TCP_NODELAY is irrelevant). The address is numeric IPv4
// or IPv6 (no name lookup: resolving waterlinked-dvl.local would block the loop); the
// A50's static fallback address is 192.168.194.95 [networking.md].
// Everything else (back-off, receive timeout, budget, counters): stream_dvl.hpp.
#pragma once

#include <cstdint>
#include <string>

#include "rov/hal/linux_tcp/stream_dvl.hpp"

namespace rov::hal::linux_tcp {

struct A50TcpConfig {
  std::string address = "192.168.194.95";  ///< numeric IPv4 / IPv6 of the DVL
  std::uint16_t port = 16171;              ///< A50 JSON server
  LinkConfig link{};
  rov::dvl::DecoderConfig decoder{};  ///< protocol is forced to kJson
};

class A50TcpDvl final : public StreamDvl {
 public:
  explicit A50TcpDvl(const A50TcpConfig& config);
  ~A50TcpDvl() override = default;

  [[nodiscard]] const A50TcpConfig& config() const { return config_; }

 private:
  bool validate_endpoint(char* err, std::size_t n) const override;
  Attempt start_attempt(int* fd) override;
  Attempt finish_attempt(int fd) override;
  const char* name() const override { return name_.data(); }

  A50TcpConfig config_;
  std::array<char, 96> name_{};
};

}  // namespace rov::hal::linux_tcp
