#include "commands.hpp"

#include <fcntl.h>
#include <sys/socket.h>
#include <sys/un.h>
#include <unistd.h>

#include <cerrno>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>

namespace rov::fw {

namespace {
bool word_is(const char* s, std::size_t n, const char* w) {
  const std::size_t k = std::strlen(w);
  return n == k && std::strncmp(s, w, k) == 0;
}
}  // namespace

Command parse_command(const char* line, std::size_t n) {
  Command c;
  // Trim spaces and a trailing CR.
  while (n > 0 && (line[n - 1] == ' ' || line[n - 1] == '\r' || line[n - 1] == '\t')) --n;
  std::size_t i = 0;
  while (i < n && (line[i] == ' ' || line[i] == '\t')) ++i;
  const char* w = line + i;
  std::size_t wl = 0;
  while (i + wl < n && line[i + wl] != ' ' && line[i + wl] != '\t') ++wl;
  const char* arg = w + wl;
  std::size_t al = n - i - wl;
  while (al > 0 && (*arg == ' ' || *arg == '\t')) {
    ++arg;
    --al;
  }
  if (word_is(w, wl, "arm") && al == 0) return {CommandKind::kArm, 0.0, ""};
  if (word_is(w, wl, "disarm") && al == 0) return {CommandKind::kDisarm, 0.0, ""};
  if (word_is(w, wl, "clear") && al == 0) return {CommandKind::kClear, 0.0, ""};
  if (word_is(w, wl, "status") && al == 0) return {CommandKind::kStatus, 0.0, ""};
  if (word_is(w, wl, "heading")) {
    // Locale-independent decimal: [-]digits[.digits]
    if (al == 0 || al > 24) return {CommandKind::kInvalid, 0.0, "heading needs a number of degrees"};
    double v = 0.0, scale = 1.0;
    bool neg = false, dot = false, digit = false;
    for (std::size_t k = 0; k < al; ++k) {
      const char ch = arg[k];
      if (k == 0 && (ch == '-' || ch == '+')) {
        neg = ch == '-';
      } else if (ch == '.' && !dot) {
        dot = true;
      } else if (ch >= '0' && ch <= '9') {
        digit = true;
        if (dot) {
          scale /= 10.0;
          v += (ch - '0') * scale;
        } else {
          v = v * 10.0 + (ch - '0');
        }
      } else {
        return {CommandKind::kInvalid, 0.0, "heading needs a number of degrees"};
      }
    }
    if (!digit || !std::isfinite(v) || v > 1e6)
      return {CommandKind::kInvalid, 0.0, "heading needs a number of degrees"};
    return {CommandKind::kHeading, neg ? -v : v, ""};
  }
  return {CommandKind::kInvalid, 0.0, "unknown command"};
}

CommandServer::~CommandServer() { close(); }

std::string CommandServer::open(const std::string& path) {
  close();
  sockaddr_un addr{};
  if (path.empty() || path.size() >= sizeof addr.sun_path) return "command socket path empty or too long: " + path;
  fd_ = ::socket(AF_UNIX, SOCK_STREAM | SOCK_NONBLOCK | SOCK_CLOEXEC, 0);
  if (fd_ < 0) return std::string("command socket: ") + std::strerror(errno);
  addr.sun_family = AF_UNIX;
  std::memcpy(addr.sun_path, path.c_str(), path.size() + 1);
  ::unlink(path.c_str());
  if (::bind(fd_, reinterpret_cast<const sockaddr*>(&addr), sizeof addr) != 0 || ::listen(fd_, 4) != 0) {
    const std::string err = "command socket " + path + ": " + std::strerror(errno);
    ::close(fd_);
    fd_ = -1;
    return err;
  }
  path_ = path;
  return {};
}

void CommandServer::close() {
  for (auto& c : clients_) drop(c);
  if (fd_ >= 0) {
    ::close(fd_);
    fd_ = -1;
    ::unlink(path_.c_str());
  }
}

void CommandServer::accept_new() {
  if (fd_ < 0) return;
  for (;;) {
    const int c = ::accept4(fd_, nullptr, nullptr, SOCK_NONBLOCK | SOCK_CLOEXEC);
    if (c < 0) return;
    bool placed = false;
    for (auto& slot : clients_) {
      if (slot.fd < 0) {
        slot = Client{};
        slot.fd = c;
        placed = true;
        break;
      }
    }
    if (!placed) {
      const char msg[] = "error too many clients\n";
      (void)!::send(c, msg, sizeof msg - 1, MSG_NOSIGNAL | MSG_DONTWAIT);
      ::close(c);
    }
  }
}

int CommandServer::next_line(Client& c, char* out, std::size_t cap, std::size_t& n) {
  for (;;) {
    for (std::size_t i = 0; i < c.len; ++i) {
      if (c.buf[i] != '\n') continue;
      const bool too_long = c.overflow;
      n = i < cap ? i : cap - 1;
      std::memcpy(out, c.buf.data(), n);
      out[n] = '\0';
      std::memmove(c.buf.data(), c.buf.data() + i + 1, c.len - i - 1);
      c.len -= i + 1;
      c.overflow = false;
      if (too_long) {
        send_reply(c, "error line too long");
        continue;
      }
      return 1;
    }
    if (c.len == c.buf.size()) {  // no newline in a full buffer: discard until the next one
      c.len = 0;
      c.overflow = true;
    }
    const ssize_t r = ::recv(c.fd, c.buf.data() + c.len, c.buf.size() - c.len, MSG_DONTWAIT);
    if (r > 0) {
      c.len += static_cast<std::size_t>(r);
      continue;
    }
    if (r == 0 || (errno != EAGAIN && errno != EWOULDBLOCK && errno != EINTR)) {
      drop(c);
      return -1;
    }
    return 0;
  }
}

void CommandServer::send_reply(Client& c, const char* text) {
  if (c.fd < 0) return;
  char buf[1100];
  const int n = std::snprintf(buf, sizeof buf, "%s\n", text);
  if (n <= 0) return;
  if (::send(c.fd, buf, static_cast<std::size_t>(n), MSG_NOSIGNAL | MSG_DONTWAIT) < 0 && errno != EAGAIN) drop(c);
}

void CommandServer::drop(Client& c) {
  if (c.fd >= 0) ::close(c.fd);
  c = Client{};
}

}  // namespace rov::fw
