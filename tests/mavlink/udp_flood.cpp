// A bounded UDP flood for tests/mavlink/mavlink_gcs.py (loopback only): one socket sends the
// same datagram RATE times a second for SECONDS, paced in 1 ms bursts on CLOCK_MONOTONIC,
// then prints one line
//   FLOOD sent=N refused=E seconds=S rate=R t0=MONO_S t1=MONO_S
// (t0/t1: CLOCK_MONOTONIC at the first and after the last send). Exit 0; 2 on bad arguments.
//   udp_flood 127.0.0.1 PORT RATE SECONDS HEX_DATAGRAM
// The address must be 127.x.x.x: this is a test tool, not a network load generator.
#include <arpa/inet.h>
#include <netinet/in.h>
#include <sys/socket.h>
#include <unistd.h>

#include <cerrno>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <ctime>
#include <string>
#include <vector>

namespace {

std::int64_t mono_ns() {
  timespec ts{};
  ::clock_gettime(CLOCK_MONOTONIC, &ts);
  return static_cast<std::int64_t>(ts.tv_sec) * 1'000'000'000 + ts.tv_nsec;
}

int usage() {
  std::fprintf(stderr, "usage: udp_flood 127.0.0.1 PORT RATE(1..100000) SECONDS(0..30] HEX_DATAGRAM\n");
  return 2;
}

}  // namespace

int main(int argc, char** argv) {
  if (argc != 6) return usage();
  sockaddr_in dst{};
  dst.sin_family = AF_INET;
  if (::inet_pton(AF_INET, argv[1], &dst.sin_addr) != 1 || (ntohl(dst.sin_addr.s_addr) >> 24) != 127) return usage();
  const long port = std::strtol(argv[2], nullptr, 10);
  const double rate = std::strtod(argv[3], nullptr);
  const double seconds = std::strtod(argv[4], nullptr);
  if (port < 1 || port > 65535 || !(rate >= 1.0 && rate <= 100000.0) || !(seconds > 0.0 && seconds <= 30.0)) {
    return usage();
  }
  dst.sin_port = htons(static_cast<std::uint16_t>(port));
  const std::string hex = argv[5];
  if (hex.empty() || hex.size() % 2 != 0 || hex.size() > 2 * 65000) return usage();
  std::vector<std::uint8_t> dgram(hex.size() / 2);
  for (std::size_t i = 0; i < dgram.size(); ++i) {
    dgram[i] = static_cast<std::uint8_t>(std::strtoul(hex.substr(2 * i, 2).c_str(), nullptr, 16));
  }
  const int fd = ::socket(AF_INET, SOCK_DGRAM | SOCK_CLOEXEC, 0);
  if (fd < 0) {
    std::perror("socket");
    return 1;
  }
  const std::int64_t t0 = mono_ns();
  const auto end = t0 + static_cast<std::int64_t>(seconds * 1e9);
  std::uint64_t sent = 0, refused = 0;
  std::int64_t next = t0;
  while (true) {
    const std::int64_t now = mono_ns();
    if (now >= end) break;
    // Send what is due by now (1 ms bursts), then sleep until the next millisecond.
    const auto due = static_cast<std::uint64_t>(static_cast<double>(now - t0) * 1e-9 * rate) + 1;
    while (sent + refused < due) {
      if (::sendto(fd, dgram.data(), dgram.size(), 0, reinterpret_cast<const sockaddr*>(&dst), sizeof dst) ==
          static_cast<ssize_t>(dgram.size())) {
        ++sent;
      } else {
        ++refused;  // ECONNREFUSED (no listener), ENOBUFS
      }
    }
    next += 1'000'000;
    const timespec ts{static_cast<time_t>(next / 1'000'000'000), static_cast<long>(next % 1'000'000'000)};
    while (::clock_nanosleep(CLOCK_MONOTONIC, TIMER_ABSTIME, &ts, nullptr) == EINTR) {
    }
  }
  const std::int64_t t1 = mono_ns();
  const double span = static_cast<double>(t1 - t0) * 1e-9;
  std::printf("FLOOD sent=%llu refused=%llu seconds=%.3f rate=%.0f t0=%.6f t1=%.6f\n",
              static_cast<unsigned long long>(sent), static_cast<unsigned long long>(refused), span,
              static_cast<double>(sent) / span, static_cast<double>(t0) * 1e-9, static_cast<double>(t1) * 1e-9);
  ::close(fd);
  return 0;
}
