// A pseudo-terminal pair standing in for a serial line: the tests and the host-in-the-loop
// simulator play the device (an MRU, a GPS...) on the master side while the code under
// test opens the slave path (or a stable symlink to it) exactly like /dev/ttyUSB0.
//
//   PtyPair pty;
//   PtyOptions opt;
//   opt.symlink_path = "/tmp/rov-sim/mru";     // optional stable name
//   if (!pty.open(opt)) { fprintf(stderr, "%s\n", pty.last_error()); }
//   pty.write_all(bytes, n, 1000);              // device -> backend
//   pty.close();                                 // the backend sees a hang-up (POLLHUP/EIO)
//
// Both sides are put in raw mode (cfmakeraw: 8 bits, no echo, no CR/LF translation, no
// signals, no XON/XOFF), so every byte passes unchanged. The master is nonblocking by
// default; write_all() waits for room with poll(). The pair keeps its own slave fd open
// (option keep_slave_open): without any open slave a Linux master reads EIO and the tty
// settings are lost between a backend's close and reopen.
//
// The symlink is made atomically (a temporary link renamed over the path), so a restarted
// simulator can replace a stale link while a backend retries; an existing path that is not
// a symlink is never replaced. close() removes the link only if it still points at this
// pair's slave. Not thread-safe; movable, not copyable; no exceptions.
#pragma once

#include <array>
#include <cstddef>
#include <string>

namespace rov::hal::linux_serial {

struct PtyOptions {
  bool raw = true;                 ///< cfmakeraw on both sides
  bool master_nonblocking = true;  ///< O_NONBLOCK on the master fd
  bool keep_slave_open = true;     ///< hold a slave fd for the pair's lifetime
  std::string symlink_path;        ///< empty: no symlink
};

class PtyPair {
 public:
  PtyPair() = default;
  ~PtyPair();
  PtyPair(const PtyPair&) = delete;
  PtyPair& operator=(const PtyPair&) = delete;
  PtyPair(PtyPair&& other) noexcept;
  PtyPair& operator=(PtyPair&& other) noexcept;

  /// Creates the pair (closing any previous one). False on failure, see last_error().
  bool open(const PtyOptions& options = PtyOptions{});
  /// Closes both sides (a hang-up for whoever has the slave open) and removes the symlink.
  void close();
  /// Closes only the pair's own slave fd (keep_slave_open = true otherwise).
  void close_slave();

  [[nodiscard]] bool is_open() const { return master_ >= 0; }
  [[nodiscard]] int master_fd() const { return master_; }
  /// The pair's own slave fd, or -1 (keep_slave_open = false or close_slave()).
  [[nodiscard]] int slave_fd() const { return slave_; }
  /// e.g. "/dev/pts/7"; empty when closed.
  [[nodiscard]] const std::string& slave_path() const { return slave_path_; }
  /// The symlink made by open(), or empty.
  [[nodiscard]] const std::string& symlink_path() const { return symlink_path_; }
  /// What the device under test should open: the symlink if any, else the slave path.
  [[nodiscard]] const std::string& device_path() const { return symlink_path_.empty() ? slave_path_ : symlink_path_; }

  /// Writes all n bytes to the master, waiting up to timeout_ms in total for room
  /// (timeout_ms < 0: no limit). False on error or timeout (part may have been written).
  bool write_all(const void* data, std::size_t n, int timeout_ms);
  /// Reads what the master has (what the backend wrote), nonblocking. -1 on error.
  long read_some(void* data, std::size_t n);

  [[nodiscard]] const char* last_error() const { return error_.data(); }

  /// cfmakeraw (8N1, CLOCAL | CREAD, VMIN 1, VTIME 0) on fd. False with errno on failure.
  static bool make_raw(int fd);

 private:
  void set_error(const char* what, int err);
  bool make_symlink(const std::string& path);

  int master_ = -1;
  int slave_ = -1;
  std::string slave_path_;
  std::string symlink_path_;
  std::array<char, 256> error_{};
};

}  // namespace rov::hal::linux_serial
