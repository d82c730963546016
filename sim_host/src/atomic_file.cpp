#include "atomic_file.hpp"

#include <unistd.h>

#include <cerrno>
#include <cstring>

namespace rov::sim {

AtomicFile::AtomicFile(std::string path) : path_(std::move(path)) {
  tmp_ = path_ + ".tmp." + std::to_string(::getpid());
  f_ = std::fopen(tmp_.c_str(), "w");
  if (f_ == nullptr) {
    error_ = "cannot write " + path_ + ": " + std::strerror(errno);
  }
}

AtomicFile::~AtomicFile() {
  if (f_ != nullptr) {
    std::fclose(f_);
    std::remove(tmp_.c_str());
  }
}

std::string AtomicFile::commit() {
  if (f_ == nullptr) return error_.empty() ? "file already committed" : error_;
  const bool write_ok = std::fflush(f_) == 0 && std::ferror(f_) == 0;
  const bool close_ok = std::fclose(f_) == 0;
  f_ = nullptr;
  if (!write_ok || !close_ok) {
    std::remove(tmp_.c_str());
    return "cannot write " + path_ + ": " + std::strerror(errno);
  }
  if (std::rename(tmp_.c_str(), path_.c_str()) != 0) {
    const std::string err = "cannot rename " + tmp_ + " to " + path_ + ": " + std::strerror(errno);
    std::remove(tmp_.c_str());
    return err;
  }
  return {};
}

}  // namespace rov::sim
