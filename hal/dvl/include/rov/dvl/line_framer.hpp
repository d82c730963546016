// Bytes in, complete text lines out, over a fixed buffer the caller owns.
//
// A line ends at '\n' or '\r' (the A50 ends JSON lines with "\r\n" [WLPY] and serial
// sentences with "\n", "\r\n" or "\r" [WLS]; PROTOCOL.md, "Network", "Serial protocol"); the
// terminator is not part of the line and empty lines are skipped. A completed line is
// NUL-terminated in the buffer and may be modified in place (the JSON parser does) until the
// next push().
//
// Bad input never grows memory: a line longer than the buffer (capacity - 1 characters) is
// counted once and discarded up to its terminator; a line containing a control byte (below
// 0x20 other than '\t', or 0x7F; NUL included) is discarded at its end and counted. Bytes
// 0x80..0xFF pass (UTF-8 in JSON strings).
//
// No heap, no exceptions, no OS headers.
#pragma once

#include <cstddef>
#include <cstdint>

namespace rov::dvl {

struct LineFramerCounters {
  std::uint64_t bytes = 0;          ///< bytes pushed
  std::uint64_t lines = 0;          ///< complete, clean lines handed out
  std::uint64_t overlong = 0;       ///< lines discarded for exceeding the buffer
  std::uint64_t control_bytes = 0;  ///< lines discarded for a control byte
};

class LineFramer {
 public:
  /// storage: capacity bytes owned by the caller, >= 2 (longest line = capacity - 1).
  LineFramer(char* storage, std::size_t capacity) : buf_(storage), capacity_(capacity) { reset(); }

  /// Consumes bytes up to and including the terminator of the first line that completes,
  /// or all n bytes. Returns the number consumed; *complete is true when line() holds a new
  /// line. data may be null only when n is 0.
  std::size_t push(const std::uint8_t* data, std::size_t n, bool* complete);

  /// The last completed line (NUL-terminated, writable), valid until the next push().
  [[nodiscard]] char* line() { return buf_; }
  [[nodiscard]] std::size_t line_length() const { return line_length_; }

  /// Drops a partial line (after a reconnect: old bytes are never merged with new ones).
  void reset();

  [[nodiscard]] std::size_t capacity() const { return capacity_; }
  [[nodiscard]] const LineFramerCounters& counters() const { return counters_; }

 private:
  char* buf_;
  std::size_t capacity_;
  std::size_t length_ = 0;       ///< bytes of the line being assembled
  std::size_t line_length_ = 0;  ///< length of the completed line
  bool overlong_ = false;        ///< discarding up to the next terminator
  bool tainted_ = false;         ///< a control byte was seen in this line
  LineFramerCounters counters_{};
};

}  // namespace rov::dvl
