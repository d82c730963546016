// A file that appears under its name only when complete: written to "<name>.tmp.<pid>"
// and renamed on commit(); removed if never committed. Errors are one-line strings.
#pragma once

#include <cstdio>
#include <string>

namespace rov::sim {

class AtomicFile {
 public:
  explicit AtomicFile(std::string path);
  ~AtomicFile();
  AtomicFile(const AtomicFile&) = delete;
  AtomicFile& operator=(const AtomicFile&) = delete;

  [[nodiscard]] bool ok() const { return f_ != nullptr; }
  [[nodiscard]] std::FILE* get() const { return f_; }
  [[nodiscard]] const std::string& error() const { return error_; }
  /// Flushes, closes and renames into place. Empty string on success.
  std::string commit();

 private:
  std::string path_;
  std::string tmp_;
  std::FILE* f_ = nullptr;
  std::string error_;
};

}  // namespace rov::sim
