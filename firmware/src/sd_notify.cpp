#include "sd_notify.hpp"

#include <sys/socket.h>
#include <sys/un.h>
#include <unistd.h>

#include <cerrno>
#include <cstddef>
#include <cstdlib>
#include <cstring>
#include <limits>

namespace rov::fw {

namespace {

// A positive decimal integer (the whole string), else 0.
std::int64_t parse_positive(const char* s) {
  if (s == nullptr || *s == '\0') return 0;
  char* end = nullptr;
  errno = 0;
  const long long v = std::strtoll(s, &end, 10);
  if (errno != 0 || end == s || *end != '\0' || v <= 0) return 0;
  return static_cast<std::int64_t>(v);
}

}  // namespace

SdNotify::SdNotify() {
  const char* p = std::getenv("NOTIFY_SOCKET");
  if (p == nullptr || (p[0] != '/' && p[0] != '@')) return;
  const std::size_t n = std::strlen(p);
  if (n >= sizeof path_) return;
  std::memcpy(path_, p, n);
  if (path_[0] == '@') path_[0] = '\0';  // abstract namespace
  path_len_ = static_cast<unsigned>(n);
  fd_ = ::socket(AF_UNIX, SOCK_DGRAM | SOCK_CLOEXEC, 0);
  const std::int64_t usec = parse_positive(std::getenv("WATCHDOG_USEC"));
  const char* pid = std::getenv("WATCHDOG_PID");
  const bool ours = pid == nullptr || parse_positive(pid) == static_cast<std::int64_t>(::getpid());
  if (ours && usec < std::numeric_limits<std::int64_t>::max() / 1000) watchdog_ns_ = usec * 1000;
}

SdNotify::~SdNotify() {
  if (fd_ >= 0) ::close(fd_);
}

void SdNotify::send(const char* state) const {
  if (fd_ < 0) return;
  sockaddr_un addr{};
  addr.sun_family = AF_UNIX;
  std::memcpy(addr.sun_path, path_, path_len_);
  const auto len = static_cast<socklen_t>(offsetof(sockaddr_un, sun_path) + path_len_);
  (void)!::sendto(fd_, state, std::strlen(state), MSG_NOSIGNAL | MSG_DONTWAIT, reinterpret_cast<const sockaddr*>(&addr),
                  len);
}

bool WatchdogFeeder::due(std::int64_t now_ns, std::uint64_t cycles) {
  if (interval_ns_ <= 0 || cycles <= last_cycles_) return false;  // off, or no cycle completed since
  if (last_cycles_ != 0 && now_ns - last_ns_ < interval_ns_) return false;
  last_ns_ = now_ns;
  last_cycles_ = cycles;
  return true;
}

}  // namespace rov::fw
