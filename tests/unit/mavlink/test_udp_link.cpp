// hal/linux_udp: the UDP transport on loopback (real sockets, no timing assertions).
#include "rov/hal/linux_udp/udp_link.hpp"

#include <arpa/inet.h>
#include <gtest/gtest.h>
#include <netinet/in.h>
#include <sys/socket.h>
#include <unistd.h>

#include <cstring>
#include <string>

namespace {

using rov::hal::Status;
using rov::hal::linux_udp::UdpLink;
using rov::hal::linux_udp::UdpLinkConfig;

struct Peer {
  int fd = -1;
  sockaddr_in addr{};
  Peer() {
    fd = ::socket(AF_INET, SOCK_DGRAM | SOCK_CLOEXEC, 0);
    addr.sin_family = AF_INET;
    addr.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
    ::bind(fd, reinterpret_cast<sockaddr*>(&addr), sizeof addr);
    socklen_t l = sizeof addr;
    ::getsockname(fd, reinterpret_cast<sockaddr*>(&addr), &l);
    timeval tv{2, 0};
    ::setsockopt(fd, SOL_SOCKET, SO_RCVTIMEO, &tv, sizeof tv);
  }
  ~Peer() { ::close(fd); }
  void send_to(std::uint16_t port, const std::string& s) const {
    sockaddr_in to{};
    to.sin_family = AF_INET;
    to.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
    to.sin_port = htons(port);
    ::sendto(fd, s.data(), s.size(), 0, reinterpret_cast<sockaddr*>(&to), sizeof to);
  }
  std::string recv() const {
    char b[2048];
    const ssize_t n = ::recv(fd, b, sizeof b, 0);
    return n > 0 ? std::string(b, static_cast<std::size_t>(n)) : std::string();
  }
};

/// Polls until `want` datagrams arrived (loopback delivery is immediate, but be safe).
std::size_t receive_until(UdpLink& u, std::size_t want, std::size_t& total) {
  std::size_t last = 0;
  for (int i = 0; i < 1000 && total < want; ++i) {
    last = u.receive_batch();
    total += last;
    if (last == 0) ::usleep(1000);
  }
  return last;
}

TEST(UdpLink, BadConfigurationIsAnErrorValue) {
  UdpLinkConfig c;
  c.bind_address = "not-an-ip";
  UdpLink a(c);
  EXPECT_EQ(a.open(), Status::kBadArgument);
  EXPECT_NE(std::string(a.error_text()).find("bind address"), std::string::npos);
  c.bind_address = "127.0.0.1";
  c.topside = "127.0.0.1";
  UdpLink b(c);
  EXPECT_EQ(b.open(), Status::kBadArgument);
  c.topside = "";
  c.rx_budget = 0;
  UdpLink d(c);
  EXPECT_EQ(d.open(), Status::kBadArgument);
}

TEST(UdpLink, PortInUseNamesTheAddress) {
  Peer p;
  UdpLinkConfig c;
  c.bind_address = "127.0.0.1";
  c.port = ntohs(p.addr.sin_port);
  UdpLink u(c);
  EXPECT_EQ(u.open(), Status::kNotOpen);
  EXPECT_NE(std::string(u.error_text()).find("bind 127.0.0.1:"), std::string::npos) << u.error_text();
  EXPECT_NE(std::string(u.error_text()).find("in use"), std::string::npos) << u.error_text();
}

TEST(UdpLink, ReceivesWithinTheBudgetAndRepliesToTheGcsPeer) {
  UdpLinkConfig c;
  c.bind_address = "127.0.0.1";
  c.port = 0;
  c.rx_budget = 4;
  UdpLink u(c);
  ASSERT_EQ(u.open(), Status::kOk) << u.error_text();
  ASSERT_NE(u.bound_port(), 0);
  EXPECT_FALSE(u.has_peer());
  EXPECT_FALSE(u.send(reinterpret_cast<const std::uint8_t*>("x"), 1));
  EXPECT_EQ(u.counters().tx_no_peer, 1U);
  Peer p;
  for (int i = 0; i < 10; ++i) p.send_to(u.bound_port(), "d" + std::to_string(i));
  std::size_t total = 0;
  // Never more than the budget per call; all 10 arrive over several calls.
  for (int i = 0; i < 1000 && total < 10; ++i) {
    const std::size_t n = u.receive_batch();
    ASSERT_LE(n, 4U);
    if (total == 0 && n > 0) {
      EXPECT_EQ(std::string(reinterpret_cast<const char*>(u.datagram(0).data), u.datagram(0).len), "d0");
    }
    total += n;
    if (n == 0) ::usleep(1000);
  }
  EXPECT_EQ(total, 10U);
  EXPECT_GE(u.counters().rx_budget_full, 2U);
  u.set_gcs_peer(u.datagram(0).from);
  EXPECT_TRUE(u.has_peer());
  ASSERT_TRUE(u.send(reinterpret_cast<const std::uint8_t*>("reply"), 5));
  EXPECT_EQ(p.recv(), "reply");
  EXPECT_EQ(u.counters().tx_datagrams, 1U);
}

TEST(UdpLink, OversizeDatagramIsMarked) {
  UdpLinkConfig c;
  c.bind_address = "127.0.0.1";
  c.port = 0;
  UdpLink u(c);
  ASSERT_EQ(u.open(), Status::kOk);
  Peer p;
  p.send_to(u.bound_port(), std::string(5000, 'x'));
  std::size_t total = 0;
  receive_until(u, 1, total);
  ASSERT_EQ(total, 1U);
  EXPECT_GT(u.datagram(0).len, rov::mavlink::kMaxDatagramBytes);
  EXPECT_EQ(u.counters().rx_oversize, 1U);
}

TEST(UdpLink, FixedTopsideIsUsedAndNotReplaced) {
  Peer top;
  const std::string ep = "127.0.0.1:" + std::to_string(ntohs(top.addr.sin_port));
  UdpLinkConfig c;
  c.bind_address = "127.0.0.1";
  c.port = 0;
  c.topside = ep.c_str();
  UdpLink u(c);
  ASSERT_EQ(u.open(), Status::kOk) << u.error_text();
  EXPECT_TRUE(u.has_peer());
  rov::mavlink::PeerAddress other;
  ASSERT_TRUE(rov::hal::linux_udp::parse_endpoint("127.0.0.1:9", other));
  u.set_gcs_peer(other);
  ASSERT_TRUE(u.send(reinterpret_cast<const std::uint8_t*>("hb"), 2));
  EXPECT_EQ(top.recv(), "hb");
  char text[64];
  rov::hal::linux_udp::format_endpoint(u.peer(), text, sizeof text);
  EXPECT_EQ(std::string(text), ep);
}

TEST(UdpLink, EndpointParsing) {
  rov::mavlink::PeerAddress a;
  EXPECT_TRUE(rov::hal::linux_udp::parse_endpoint("192.168.2.1:14550", a));
  char t[64];
  rov::hal::linux_udp::format_endpoint(a, t, sizeof t);
  EXPECT_STREQ(t, "192.168.2.1:14550");
  EXPECT_TRUE(rov::hal::linux_udp::parse_endpoint("[::1]:14550", a));
  rov::hal::linux_udp::format_endpoint(a, t, sizeof t);
  EXPECT_STREQ(t, "[::1]:14550");
  for (const char* bad : {"", "192.168.2.1", "192.168.2.1:", "192.168.2.1:0", "192.168.2.1:65536", "host:14550",
                          "::1:14550", "[::1]14550", "1.2.3.4:12x"}) {
    EXPECT_FALSE(rov::hal::linux_udp::parse_endpoint(bad, a)) << bad;
  }
}

}  // namespace
