// Fast CSV output for rov_sim's files. Numbers are formatted with std::to_chars: a double
// (or float) in its shortest round-trip form, so parsing the text gives back exactly the
// value that was written; integers in decimal. Rows are collected in a 64 KiB buffer and
// written with fwrite in large blocks. (fprintf("%.9g") per number was most of the time of
// `rov_sim paper`, and lost digits.)
//
//   CsvWriter w(file.get());
//   w.text("t,x").end_row();
//   w.num(t).num(x).end_row();
//   if (!w.flush()) ...  // before the file is closed; errors are also left in ferror(file)
#pragma once

#include <array>
#include <charconv>
#include <cstdio>
#include <cstring>
#include <string_view>
#include <system_error>
#include <type_traits>

namespace rov::sim {

class CsvWriter {
 public:
  explicit CsvWriter(std::FILE* f) : f_(f) {}
  ~CsvWriter() { (void)flush(); }
  CsvWriter(const CsvWriter&) = delete;
  CsvWriter& operator=(const CsvWriter&) = delete;

  /// One field: a floating-point value (shortest round trip; nan, inf, -inf) or an integer.
  template <class T>
  CsvWriter& num(T v) {
    static_assert(std::is_arithmetic_v<T> && !std::is_same_v<T, bool>, "a number");
    room(kMaxField);
    separate();
    const auto r = std::to_chars(buf_.data() + len_, buf_.data() + buf_.size(), v);
    if (r.ec == std::errc{}) {
      len_ = static_cast<std::size_t>(r.ptr - buf_.data());
    } else {
      ok_ = false;  // cannot happen with kMaxField of room
    }
    return *this;
  }

  /// One field written as it is (the caller quotes it if it needs quoting).
  CsvWriter& field(std::string_view s) {
    separate_raw();
    return text(s);
  }

  /// Text appended as it is, no separator (e.g. a whole header line).
  CsvWriter& text(std::string_view s) {
    if (s.size() > buf_.size() - len_) {
      (void)flush();
      if (s.size() > buf_.size()) {
        write(s.data(), s.size());
        return *this;
      }
    }
    std::memcpy(buf_.data() + len_, s.data(), s.size());
    len_ += s.size();
    return *this;
  }

  CsvWriter& end_row() {
    room(1U);
    buf_[len_++] = '\n';
    first_ = true;
    return *this;
  }

  /// Writes the buffer out. False if any write so far fell short.
  bool flush() {
    if (len_ > 0U) {
      write(buf_.data(), len_);
      len_ = 0U;
    }
    return ok_;
  }

 private:
  // Longest to_chars output: a shortest double ("-2.2250738585072014e-308", 24) or a 64-bit
  // integer (20), plus the separator.
  static constexpr std::size_t kMaxField = 32U;

  void room(std::size_t n) {
    if (buf_.size() - len_ < n) (void)flush();
  }
  void separate() {
    if (!first_) buf_[len_++] = ',';
    first_ = false;
  }
  void separate_raw() {
    room(1U);
    separate();
  }
  void write(const char* p, std::size_t n) {
    if (f_ == nullptr || std::fwrite(p, 1U, n, f_) != n) ok_ = false;
  }

  std::FILE* f_;
  std::array<char, 65536> buf_{};
  std::size_t len_ = 0U;
  bool first_ = true;
  bool ok_ = true;
};

}  // namespace rov::sim
