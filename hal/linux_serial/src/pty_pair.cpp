#include "rov/hal/linux_serial/pty_pair.hpp"

#include <fcntl.h>
#include <poll.h>
#include <sys/stat.h>
#include <termios.h>
#include <unistd.h>

#include <cerrno>
#include <climits>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <ctime>
#include <utility>

namespace rov::hal::linux_serial {
namespace {

std::int64_t monotonic_ms() {
  timespec ts{};
  ::clock_gettime(CLOCK_MONOTONIC, &ts);
  return static_cast<std::int64_t>(ts.tv_sec) * 1000 + ts.tv_nsec / 1'000'000;
}

}  // namespace

PtyPair::~PtyPair() { close(); }

PtyPair::PtyPair(PtyPair&& other) noexcept
    : master_(std::exchange(other.master_, -1)),
      slave_(std::exchange(other.slave_, -1)),
      slave_path_(std::move(other.slave_path_)),
      symlink_path_(std::move(other.symlink_path_)),
      error_(other.error_) {
  other.slave_path_.clear();
  other.symlink_path_.clear();
}

PtyPair& PtyPair::operator=(PtyPair&& other) noexcept {
  if (this != &other) {
    close();
    master_ = std::exchange(other.master_, -1);
    slave_ = std::exchange(other.slave_, -1);
    slave_path_ = std::move(other.slave_path_);
    symlink_path_ = std::move(other.symlink_path_);
    other.slave_path_.clear();
    other.symlink_path_.clear();
    error_ = other.error_;
  }
  return *this;
}

void PtyPair::set_error(const char* what, int err) {
  char msg[96];
  const char* text = ::strerror_r(err, msg, sizeof msg);  // GNU variant
  std::snprintf(error_.data(), error_.size(), "pty: %s: %s", what, text);
}

bool PtyPair::make_raw(int fd) {
  termios t{};
  if (::tcgetattr(fd, &t) != 0) {
    return false;
  }
  ::cfmakeraw(&t);
  t.c_cflag |= static_cast<tcflag_t>(CLOCAL | CREAD);
  return ::tcsetattr(fd, TCSANOW, &t) == 0;
}

bool PtyPair::open(const PtyOptions& options) {
  close();
  error_[0] = '\0';
  int flags = O_RDWR | O_NOCTTY | O_CLOEXEC;
  if (options.master_nonblocking) {
    flags |= O_NONBLOCK;
  }
  const int m = ::posix_openpt(flags);
  if (m < 0) {
    set_error("posix_openpt", errno);
    return false;
  }
  char name[PATH_MAX];
  if (::grantpt(m) != 0 || ::unlockpt(m) != 0 || ::ptsname_r(m, name, sizeof name) != 0) {
    set_error("grantpt/unlockpt/ptsname_r", errno);
    (void)::close(m);
    return false;
  }
  master_ = m;
  slave_path_ = name;
  // Open the slave at least once: raw mode is a property of the slave tty, and a master
  // without any slave ever opened reads EIO.
  const int s = ::open(name, O_RDWR | O_NOCTTY | O_CLOEXEC | O_NONBLOCK);
  if (s < 0) {
    set_error("open slave", errno);
    close();
    return false;
  }
  slave_ = s;
  if (options.raw && (!make_raw(slave_) || !make_raw(master_))) {
    set_error("raw mode", errno);
    close();
    return false;
  }
  if (!options.symlink_path.empty() && !make_symlink(options.symlink_path)) {
    close();
    return false;
  }
  if (!options.keep_slave_open) {
    close_slave();
  }
  return true;
}

bool PtyPair::make_symlink(const std::string& path) {
  struct stat st {};
  if (::lstat(path.c_str(), &st) == 0 && !S_ISLNK(st.st_mode)) {
    std::snprintf(error_.data(), error_.size(), "pty: %s exists and is not a symlink; not replaced", path.c_str());
    return false;
  }
  // Atomic replacement: a temporary link in the same directory renamed over the path.
  const std::string tmp = path + ".tmp." + std::to_string(::getpid()) + "." + std::to_string(master_);
  (void)::unlink(tmp.c_str());
  if (::symlink(slave_path_.c_str(), tmp.c_str()) != 0) {
    set_error("symlink", errno);
    return false;
  }
  if (::rename(tmp.c_str(), path.c_str()) != 0) {
    set_error("rename symlink", errno);
    (void)::unlink(tmp.c_str());
    return false;
  }
  symlink_path_ = path;
  return true;
}

void PtyPair::close_slave() {
  if (slave_ >= 0) {
    (void)::close(slave_);
    slave_ = -1;
  }
}

void PtyPair::close() {
  if (!symlink_path_.empty()) {
    char target[PATH_MAX];
    const ssize_t n = ::readlink(symlink_path_.c_str(), target, sizeof target - 1U);
    if (n >= 0) {
      target[n] = '\0';
      if (slave_path_ == target) {  // still ours (not replaced by a newer pair)
        (void)::unlink(symlink_path_.c_str());
      }
    }
    symlink_path_.clear();
  }
  close_slave();
  if (master_ >= 0) {
    (void)::close(master_);
    master_ = -1;
  }
  slave_path_.clear();
}

bool PtyPair::write_all(const void* data, std::size_t n, int timeout_ms) {
  if (master_ < 0) {
    std::snprintf(error_.data(), error_.size(), "pty: write on a closed pair");
    return false;
  }
  const auto* p = static_cast<const std::uint8_t*>(data);
  const std::int64_t deadline = timeout_ms < 0 ? INT64_MAX : monotonic_ms() + timeout_ms;
  std::size_t done = 0U;
  while (done < n) {
    const ssize_t w = ::write(master_, p + done, n - done);
    if (w > 0) {
      done += static_cast<std::size_t>(w);
      continue;
    }
    if (w < 0 && errno == EINTR) {
      continue;
    }
    if (w < 0 && errno != EAGAIN && errno != EWOULDBLOCK) {
      set_error("write", errno);
      return false;
    }
    const std::int64_t left = deadline - monotonic_ms();
    if (left <= 0) {
      std::snprintf(error_.data(), error_.size(), "pty: write timed out after %zu of %zu bytes", done, n);
      return false;
    }
    pollfd pfd{};
    pfd.fd = master_;
    pfd.events = POLLOUT;
    const int wait_ms = left > 100 ? 100 : static_cast<int>(left);
    (void)::poll(&pfd, 1, wait_ms);
  }
  return true;
}

long PtyPair::read_some(void* data, std::size_t n) {
  if (master_ < 0) {
    return -1;
  }
  for (;;) {
    const ssize_t r = ::read(master_, data, n);
    if (r >= 0) {
      return static_cast<long>(r);
    }
    if (errno == EINTR) {
      continue;
    }
    if (errno == EAGAIN || errno == EWOULDBLOCK) {
      return 0;
    }
    set_error("read", errno);
    return -1;
  }
}

}  // namespace rov::hal::linux_serial
