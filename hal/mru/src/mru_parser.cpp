#include "rov/mru/mru_parser.hpp"

namespace rov::mru {

std::size_t MruParser::push(const std::uint8_t* data, std::size_t n, std::int64_t stamp_ns) {
  if (data == nullptr) {
    return 0U;
  }
  std::size_t i = 0U;
  // Each byte completes at most one telegram, so one free slot per byte is enough.
  while (i < n && count_ < kQueueCapacity) {
    MruSample s;
    const bool emitted =
        (config_.protocol == Protocol::kNmea) ? psxn_.feed(data[i], stamp_ns, &s) : em3000_.feed(data[i], stamp_ns, &s);
    ++i;
    if (emitted) {
      queue_[(head_ + count_) % kQueueCapacity] = s;
      ++count_;
    }
  }
  return i;
}

bool MruParser::pop(MruSample* out) {
  if (count_ == 0U || out == nullptr) {
    return false;
  }
  *out = queue_[head_];
  head_ = (head_ + 1U) % kQueueCapacity;
  --count_;
  return true;
}

void MruParser::reset() {
  psxn_.reset();
  em3000_.reset();
  head_ = 0U;
  count_ = 0U;
}

void MruParser::reset_counters() {
  psxn_.reset_counters();
  em3000_.reset_counters();
}

const MruCounters& MruParser::counters() const {
  return config_.protocol == Protocol::kNmea ? psxn_.counters() : em3000_.counters();
}

FrameError MruParser::last_error() const {
  return config_.protocol == Protocol::kNmea ? psxn_.last_error() : em3000_.last_error();
}

}  // namespace rov::mru
