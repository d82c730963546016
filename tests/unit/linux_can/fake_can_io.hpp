// A scripted CanIo for the unit tests: records what the bus sends, replays queued send results and
// received frames. Fixed-size storage so it can run inside the no-allocation test too.
#pragma once

#include <cstddef>
#include <cstdint>
#include <cstring>

#include "rov/dronecan/dronecan.hpp"
#include "rov/hal/linux_can/can_io.hpp"

namespace rov::hal::linux_can::test {

class FakeCanIo final : public CanIo {
 public:
  static constexpr std::size_t kCap = 512;

  IoResult send(const WireFrame& frame) override {
    ++send_calls;
    IoResult r = IoResult::kOk;
    if (next_result_ < n_results_) r = results_[next_result_++];
    if (r == IoResult::kOk && n_sent < kCap) sent[n_sent++] = frame;
    return r;
  }
  IoResult receive(WireFrame& frame, std::int64_t& stamp_ns, std::uint32_t& kernel_drops) override {
    if (rx_head_ == rx_tail_) return rx_error_ ? IoResult::kError : IoResult::kEmpty;
    frame = rx_[rx_head_].frame;
    stamp_ns = rx_[rx_head_].stamp_ns;
    kernel_drops = drops;
    rx_head_ = (rx_head_ + 1) % kCap;
    return IoResult::kOk;
  }
  [[nodiscard]] int last_errno() const override { return 0; }

  /// The next send() calls return these, in order, then kOk again.
  void script_sends(std::initializer_list<IoResult> rs) {
    n_results_ = 0;
    next_result_ = 0;
    for (IoResult r : rs) results_[n_results_++] = r;
  }
  void push_rx(const WireFrame& f, std::int64_t stamp_ns) {
    rx_[rx_tail_] = Rx{f, stamp_ns};
    rx_tail_ = (rx_tail_ + 1) % kCap;
  }
  /// Queues the frames of a codec transfer as extended data frames.
  void push_rx(const rov::dronecan::CanFrame* frames, std::size_t n, std::int64_t stamp_ns) {
    for (std::size_t i = 0; i < n; ++i) {
      WireFrame w;
      w.can_id = kWireEffFlag | frames[i].id;
      w.len = frames[i].len;
      std::memcpy(w.data, frames[i].data, 8);
      push_rx(w, stamp_ns);
    }
  }
  void push_error(std::uint32_t err_class, std::uint8_t d1 = 0, std::uint8_t len = 8) {
    WireFrame w;
    w.can_id = kWireErrFlag | err_class;
    w.len = len;
    w.data[1] = d1;
    push_rx(w, 0);
  }
  void clear_sent() { n_sent = 0; }
  void set_rx_error(bool e) { rx_error_ = e; }

  WireFrame sent[kCap] = {};
  std::size_t n_sent = 0;
  std::size_t send_calls = 0;
  std::uint32_t drops = 0;

 private:
  struct Rx {
    WireFrame frame;
    std::int64_t stamp_ns;
  };
  IoResult results_[64] = {};
  std::size_t n_results_ = 0;
  std::size_t next_result_ = 0;
  Rx rx_[kCap] = {};
  std::size_t rx_head_ = 0;
  std::size_t rx_tail_ = 0;
  bool rx_error_ = false;
};

}  // namespace rov::hal::linux_can::test
