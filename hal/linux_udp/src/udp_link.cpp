#include "rov/hal/linux_udp/udp_link.hpp"

#include <arpa/inet.h>
#include <errno.h>
#include <netinet/in.h>
#include <sys/socket.h>
#include <unistd.h>

#include <cstdio>
#include <cstdlib>
#include <cstring>

namespace rov::hal::linux_udp {
namespace {

static_assert(sizeof(sockaddr_in6) <= sizeof(rov::mavlink::PeerAddress::bytes), "PeerAddress too small");

bool parse_address(const char* host, std::uint16_t port, rov::mavlink::PeerAddress& out) {
  out = {};
  sockaddr_in a4{};
  if (inet_pton(AF_INET, host, &a4.sin_addr) == 1) {
    a4.sin_family = AF_INET;
    a4.sin_port = htons(port);
    std::memcpy(out.bytes, &a4, sizeof a4);
    out.len = sizeof a4;
    return true;
  }
  sockaddr_in6 a6{};
  if (inet_pton(AF_INET6, host, &a6.sin6_addr) == 1) {
    a6.sin6_family = AF_INET6;
    a6.sin6_port = htons(port);
    std::memcpy(out.bytes, &a6, sizeof a6);
    out.len = sizeof a6;
    return true;
  }
  return false;
}

int family_of(const rov::mavlink::PeerAddress& a) {
  sa_family_t f = AF_UNSPEC;
  if (a.len >= sizeof f) std::memcpy(&f, a.bytes, sizeof f);
  return f;
}

}  // namespace

bool parse_endpoint(const char* text, rov::mavlink::PeerAddress& out) {
  out = {};
  if (text == nullptr) return false;
  const std::size_t n = std::strlen(text);
  if (n == 0 || n > 64) return false;
  char host[65] = {};
  const char* port_text = nullptr;
  if (text[0] == '[') {
    const char* close = std::strchr(text, ']');
    if (close == nullptr || close[1] != ':') return false;
    const auto hl = static_cast<std::size_t>(close - text - 1);
    std::memcpy(host, text + 1, hl);
    port_text = close + 2;
  } else {
    const char* colon = std::strrchr(text, ':');
    if (colon == nullptr || std::strchr(text, ':') != colon) return false;  // one colon: IPv4:PORT
    std::memcpy(host, text, static_cast<std::size_t>(colon - text));
    port_text = colon + 1;
  }
  if (*port_text == '\0') return false;
  char* end = nullptr;
  const long port = std::strtol(port_text, &end, 10);
  if (*end != '\0' || port < 1 || port > 65535) return false;
  return parse_address(host, static_cast<std::uint16_t>(port), out);
}

void format_endpoint(const rov::mavlink::PeerAddress& a, char* out, std::size_t n) {
  if (n == 0) return;
  char host[INET6_ADDRSTRLEN] = {};
  if (family_of(a) == AF_INET && a.len >= sizeof(sockaddr_in)) {
    sockaddr_in s{};
    std::memcpy(&s, a.bytes, sizeof s);
    inet_ntop(AF_INET, &s.sin_addr, host, sizeof host);
    std::snprintf(out, n, "%s:%u", host, static_cast<unsigned>(ntohs(s.sin_port)));
  } else if (family_of(a) == AF_INET6 && a.len >= sizeof(sockaddr_in6)) {
    sockaddr_in6 s{};
    std::memcpy(&s, a.bytes, sizeof s);
    inet_ntop(AF_INET6, &s.sin6_addr, host, sizeof host);
    std::snprintf(out, n, "[%s]:%u", host, static_cast<unsigned>(ntohs(s.sin6_port)));
  } else {
    std::snprintf(out, n, "none");
  }
}

UdpLink::UdpLink(const UdpLinkConfig& cfg) : cfg_(cfg) {}

Status UdpLink::fail(Status s, const char* what, int err) {
  if (err != 0) {
    std::snprintf(error_text_, sizeof error_text_, "%s: %s", what, std::strerror(err));
  } else {
    std::snprintf(error_text_, sizeof error_text_, "%s", what);
  }
  close();
  return s;
}

Status UdpLink::open() {
  close();
  error_text_[0] = '\0';
  if (cfg_.rx_budget < 1 || cfg_.rx_budget > kMaxRxBudget)
    return fail(Status::kBadArgument, "rx_budget must be 1..64", 0);
  rov::mavlink::PeerAddress local;
  if (cfg_.bind_address == nullptr || !parse_address(cfg_.bind_address, cfg_.port, local)) {
    return fail(Status::kBadArgument, "bind address is not a numeric IPv4 or IPv6 address", 0);
  }
  fixed_peer_ = cfg_.topside != nullptr && cfg_.topside[0] != '\0';
  peer_ = {};
  if (fixed_peer_) {
    if (!parse_endpoint(cfg_.topside, peer_)) return fail(Status::kBadArgument, "topside is not IP:PORT", 0);
    if (family_of(peer_) != family_of(local)) {
      return fail(Status::kBadArgument, "topside and bind address are of different families (IPv4/IPv6)", 0);
    }
  }
  const int family = family_of(local);
  fd_ = ::socket(family, SOCK_DGRAM | SOCK_NONBLOCK | SOCK_CLOEXEC, 0);
  char what[96];
  if (fd_ < 0) {
    std::snprintf(what, sizeof what, "socket(%s, SOCK_DGRAM)", family == AF_INET ? "AF_INET" : "AF_INET6");
    return fail(Status::kNotOpen, what, errno);
  }
  const int one = 1;
  // Failures here cost only the counters / the buffer size: not fatal.
  (void)::setsockopt(fd_, SOL_SOCKET, SO_RXQ_OVFL, &one, sizeof one);
  if (cfg_.rcvbuf_bytes > 0) {
    (void)::setsockopt(fd_, SOL_SOCKET, SO_RCVBUF, &cfg_.rcvbuf_bytes, sizeof cfg_.rcvbuf_bytes);
  }
  if (::bind(fd_, reinterpret_cast<const sockaddr*>(local.bytes), local.len) != 0) {
    char ep[80];
    format_endpoint(local, ep, sizeof ep);
    std::snprintf(what, sizeof what, "bind %s", ep);
    return fail(Status::kNotOpen, what, errno);
  }
  sockaddr_storage got{};
  socklen_t gl = sizeof got;
  if (::getsockname(fd_, reinterpret_cast<sockaddr*>(&got), &gl) == 0) {
    bound_port_ = family == AF_INET ? ntohs(reinterpret_cast<const sockaddr_in*>(&got)->sin_port)
                                    : ntohs(reinterpret_cast<const sockaddr_in6*>(&got)->sin6_port);
  }
  return Status::kOk;
}

void UdpLink::close() {
  if (fd_ >= 0) ::close(fd_);
  fd_ = -1;
}

std::size_t UdpLink::receive_batch() {
  if (fd_ < 0) return 0;
  mmsghdr msgs[kMaxRxBudget];
  iovec iov[kMaxRxBudget];
  const std::size_t budget = cfg_.rx_budget;
  for (std::size_t i = 0; i < budget; ++i) {
    iov[i] = {bufs_[i], kBufBytes};
    msgs[i] = {};
    msgs[i].msg_hdr.msg_name = names_[i];
    msgs[i].msg_hdr.msg_namelen = sizeof names_[i];
    msgs[i].msg_hdr.msg_iov = &iov[i];
    msgs[i].msg_hdr.msg_iovlen = 1;
    msgs[i].msg_hdr.msg_control = ctrl_[i];
    msgs[i].msg_hdr.msg_controllen = sizeof ctrl_[i];
  }
  const int got = ::recvmmsg(fd_, msgs, static_cast<unsigned>(budget), MSG_DONTWAIT, nullptr);
  if (got < 0) {
    if (errno != EAGAIN && errno != EWOULDBLOCK && errno != EINTR) ++counters_.rx_errors;
    return 0;
  }
  const auto n = static_cast<std::size_t>(got);
  for (std::size_t i = 0; i < n; ++i) {
    rov::mavlink::Datagram& d = dgrams_[i];
    d.data = bufs_[i];
    d.len = msgs[i].msg_len;
    if ((msgs[i].msg_hdr.msg_flags & MSG_TRUNC) != 0 || d.len > rov::mavlink::kMaxDatagramBytes) {
      d.len = kBufBytes;  // larger than we decode: the receiver drops it as oversize
      ++counters_.rx_oversize;
    }
    d.from = {};
    const auto nl = static_cast<std::size_t>(msgs[i].msg_hdr.msg_namelen);
    if (nl <= sizeof d.from.bytes) {
      std::memcpy(d.from.bytes, names_[i], nl);
      d.from.len = static_cast<std::uint8_t>(nl);
    }
    for (cmsghdr* c = CMSG_FIRSTHDR(&msgs[i].msg_hdr); c != nullptr; c = CMSG_NXTHDR(&msgs[i].msg_hdr, c)) {
      if (c->cmsg_level == SOL_SOCKET && c->cmsg_type == SO_RXQ_OVFL) {
        std::uint32_t total = 0;
        std::memcpy(&total, CMSG_DATA(c), sizeof total);
        if (ovfl_seen_)
          counters_.rx_kernel_dropped += static_cast<std::uint32_t>(total - last_ovfl_);
        else
          counters_.rx_kernel_dropped += total;
        ovfl_seen_ = true;
        last_ovfl_ = total;
      }
    }
  }
  counters_.rx_datagrams += n;
  if (n == budget) ++counters_.rx_budget_full;
  return n;
}

bool UdpLink::send(const std::uint8_t* data, std::size_t n) {
  if (fd_ < 0 || peer_.len == 0) {
    ++counters_.tx_no_peer;
    return false;
  }
  const ssize_t r =
      ::sendto(fd_, data, n, MSG_DONTWAIT | MSG_NOSIGNAL, reinterpret_cast<const sockaddr*>(peer_.bytes), peer_.len);
  if (r < 0) {
    if (errno == EAGAIN || errno == EWOULDBLOCK || errno == ENOBUFS) {
      ++counters_.tx_eagain;
    } else {
      ++counters_.tx_errors;
    }
    return false;
  }
  ++counters_.tx_datagrams;
  counters_.tx_bytes += static_cast<std::uint64_t>(r);
  return true;
}

void UdpLink::set_gcs_peer(const rov::mavlink::PeerAddress& from) {
  if (fixed_peer_ || from.len == 0) return;
  if (from.len == peer_.len && std::memcmp(from.bytes, peer_.bytes, from.len) == 0) return;
  peer_ = from;
  ++counters_.peer_changes;
}

}  // namespace rov::hal::linux_udp
