#include "sd_notify.hpp"

#include <sys/socket.h>
#include <sys/un.h>
#include <unistd.h>

#include <cstddef>
#include <cstdlib>
#include <cstring>

namespace rov::fw {

SdNotify::SdNotify() {
  const char* p = std::getenv("NOTIFY_SOCKET");
  if (p == nullptr || (p[0] != '/' && p[0] != '@')) return;
  const std::size_t n = std::strlen(p);
  if (n >= sizeof path_) return;
  std::memcpy(path_, p, n);
  if (path_[0] == '@') path_[0] = '\0';  // abstract namespace
  path_len_ = static_cast<unsigned>(n);
  fd_ = ::socket(AF_UNIX, SOCK_DGRAM | SOCK_CLOEXEC, 0);
  if (const char* w = std::getenv("WATCHDOG_USEC")) watchdog_ns_ = std::atoll(w) * 1000;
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

}  // namespace rov::fw
