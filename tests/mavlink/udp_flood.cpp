// A bounded UDP flood for tests/mavlink/mavlink_gcs.py (loopback only). FRAMES_FILE holds
// unsigned MAVLink 2 frames back to back (made by the test with pymavlink); each frame is one
// datagram, sent in turn, RATE datagrams a second for SECONDS from one connected socket. Every
// millisecond (CLOCK_MONOTONIC, absolute sleeps) the datagrams due by then go out with
// sendmmsg() in batches of up to 64, so a late wake-up is caught up in the next burst. Then
// one line:
//   FLOOD sent=N refused=E seconds=S rate=R calls=C t0=MONO_S t1=MONO_S
// sent: datagrams sendmmsg() reported sent; refused: datagrams that failed (ECONNREFUSED with
// no listener, ENOBUFS), each skipped; seconds: first send to after the last; rate = sent /
// seconds; calls: sendmmsg() calls. Exit 0; 2 on bad arguments or a malformed frames file.
//   udp_flood 127.0.0.1 PORT RATE SECONDS FRAMES_FILE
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
#include <fstream>
#include <iterator>
#include <vector>

namespace {

constexpr std::size_t kBatch = 64;

std::int64_t mono_ns() {
  timespec ts{};
  ::clock_gettime(CLOCK_MONOTONIC, &ts);
  return static_cast<std::int64_t>(ts.tv_sec) * 1'000'000'000 + ts.tv_nsec;
}

int usage(const char* why) {
  std::fprintf(stderr, "udp_flood: %s\nusage: udp_flood 127.0.0.1 PORT RATE(1..100000) SECONDS(0..30] FRAMES_FILE\n",
               why);
  return 2;
}

// Splits a buffer of back-to-back unsigned MAVLink 2 frames (0xFD, len, incompat 0, ...,
// 10-byte header + payload + 2-byte CRC). Empty on any malformed frame.
std::vector<std::vector<std::uint8_t>> split_frames(const std::vector<std::uint8_t>& buf) {
  std::vector<std::vector<std::uint8_t>> out;
  std::size_t at = 0;
  while (at < buf.size()) {
    if (buf.size() - at < 12 || buf[at] != 0xFD || buf[at + 2] != 0) return {};
    const std::size_t n = 12U + buf[at + 1];
    if (buf.size() - at < n) return {};
    out.emplace_back(buf.begin() + static_cast<std::ptrdiff_t>(at), buf.begin() + static_cast<std::ptrdiff_t>(at + n));
    at += n;
  }
  return out;
}

}  // namespace

int main(int argc, char** argv) {
  if (argc != 6) return usage("five arguments expected");
  sockaddr_in dst{};
  dst.sin_family = AF_INET;
  if (::inet_pton(AF_INET, argv[1], &dst.sin_addr) != 1 || (ntohl(dst.sin_addr.s_addr) >> 24) != 127) {
    return usage("the address must be 127.x.x.x");
  }
  const long port = std::strtol(argv[2], nullptr, 10);
  const double rate = std::strtod(argv[3], nullptr);
  const double seconds = std::strtod(argv[4], nullptr);
  if (port < 1 || port > 65535 || !(rate >= 1.0 && rate <= 100000.0) || !(seconds > 0.0 && seconds <= 30.0)) {
    return usage("port, rate or seconds out of range");
  }
  dst.sin_port = htons(static_cast<std::uint16_t>(port));
  std::ifstream in(argv[5], std::ios::binary);
  const std::vector<std::uint8_t> buf((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  auto frames = split_frames(buf);
  if (frames.empty()) return usage("FRAMES_FILE missing, empty or not unsigned MAVLink 2 frames back to back");

  const int fd = ::socket(AF_INET, SOCK_DGRAM | SOCK_CLOEXEC, 0);
  if (fd < 0 || ::connect(fd, reinterpret_cast<const sockaddr*>(&dst), sizeof dst) != 0) {
    std::perror("udp_flood: socket/connect");
    return 1;
  }
  // One message header per frame, used in a ring: datagram k is frame k % frames.size().
  std::vector<iovec> iov(frames.size());
  std::vector<mmsghdr> ring(frames.size() + kBatch);
  for (std::size_t i = 0; i < ring.size(); ++i) {
    auto& f = frames[i % frames.size()];
    if (i < frames.size()) iov[i] = {f.data(), f.size()};
    ring[i] = {};
    ring[i].msg_hdr.msg_iov = &iov[i % frames.size()];
    ring[i].msg_hdr.msg_iovlen = 1;
  }

  const std::int64_t t0 = mono_ns();
  const auto end = t0 + static_cast<std::int64_t>(seconds * 1e9);
  std::uint64_t sent = 0, refused = 0, calls = 0;
  std::int64_t next = t0;
  while (true) {
    const std::int64_t now = mono_ns();
    if (now >= end) break;
    const auto due = static_cast<std::uint64_t>(static_cast<double>(now - t0) * 1e-9 * rate) + 1;
    while (sent + refused < due) {
      const std::uint64_t want = due - sent - refused;
      const auto k = static_cast<unsigned>(want < kBatch ? want : kBatch);
      const std::size_t first = (sent + refused) % frames.size();
      ++calls;
      const int n = ::sendmmsg(fd, &ring[first], k, 0);
      if (n > 0) {
        sent += static_cast<std::uint64_t>(n);
      } else {
        ++refused;  // the first of the batch failed: skipped
      }
    }
    next += 1'000'000;
    if (next < mono_ns()) next = mono_ns();  // behind by more than a burst: no bunching of sleeps
    const timespec ts{static_cast<time_t>(next / 1'000'000'000), static_cast<long>(next % 1'000'000'000)};
    while (::clock_nanosleep(CLOCK_MONOTONIC, TIMER_ABSTIME, &ts, nullptr) == EINTR) {
    }
  }
  const std::int64_t t1 = mono_ns();
  const double span = static_cast<double>(t1 - t0) * 1e-9;
  std::printf("FLOOD sent=%llu refused=%llu seconds=%.3f rate=%.0f calls=%llu t0=%.6f t1=%.6f\n",
              static_cast<unsigned long long>(sent), static_cast<unsigned long long>(refused), span,
              static_cast<double>(sent) / span, static_cast<unsigned long long>(calls), static_cast<double>(t0) * 1e-9,
              static_cast<double>(t1) * 1e-9);
  ::close(fd);
  return 0;
}
