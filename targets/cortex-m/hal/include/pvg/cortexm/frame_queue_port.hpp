// CAN on the MPS2 boards under QEMU, which model no CAN controller: the port is two
// memory-backed frame queues. The app sends into the transmit queue and receives from
// the receive queue, exactly as through a controller's mailboxes and FIFO; the test
// image plays the bus: it feeds the receive queue (inject) and drains the transmit
// queue (take_sent). Bounded, no heap; a full transmit queue is SendResult::queue_full
// (what a controller with no free mailbox says), a full receive queue drops and counts
// (what a FIFO overrun does).
#pragma once

#include <array>
#include <cstddef>
#include <cstdint>

#include "pvg/hal/can.hpp"

namespace pvg::cortexm {

template <std::size_t N>
class FrameRing {
 public:
  bool push(const hal::CanFrame& f) noexcept {
    if (count_ == N) return false;
    frames_[(head_ + count_) % N] = f;
    ++count_;
    return true;
  }
  bool pop(hal::CanFrame& f) noexcept {
    if (count_ == 0) return false;
    f = frames_[head_];
    head_ = (head_ + 1) % N;
    --count_;
    return true;
  }
  std::size_t size() const noexcept { return count_; }

 private:
  std::array<hal::CanFrame, N> frames_{};
  std::size_t head_ = 0;
  std::size_t count_ = 0;
};

template <std::size_t RxFrames = 64, std::size_t TxFrames = 32>
class FrameQueuePort final : public hal::Can {
 public:
  // ---- hal::Can ----
  hal::SendResult send(const hal::CanFrame& f) noexcept override {
    if (state_ == hal::ErrorState::bus_off) return hal::SendResult::bus_off;
    if (!hal::is_valid(f)) return hal::SendResult::invalid_frame;
    if (f.fd && !fd_enabled_) return hal::SendResult::fd_not_enabled;
    return tx_.push(f) ? hal::SendResult::ok : hal::SendResult::queue_full;
  }
  bool receive(hal::CanFrame& f) noexcept override { return rx_.pop(f); }
  hal::ErrorState error_state() noexcept override { return state_; }
  // No controller behind the queues: TEC and REC unknown; rx_lost is the queue's overruns.
  hal::CanErrorCounters error_counters() noexcept override {
    hal::CanErrorCounters c;
    c.rx_lost = rx_overruns_;
    return c;
  }

  // ---- the bus side (the test image) ----
  // A frame arriving from the bus; false (and counted) when the receive queue is full.
  bool inject(const hal::CanFrame& f) noexcept {
    if (rx_.push(f)) return true;
    ++rx_overruns_;
    return false;
  }
  // The oldest frame the app sent, if any.
  bool take_sent(hal::CanFrame& f) noexcept { return tx_.pop(f); }
  void set_error_state(hal::ErrorState s) noexcept { state_ = s; }
  void enable_fd(bool on) noexcept { fd_enabled_ = on; }
  std::uint32_t rx_overruns() const noexcept { return rx_overruns_; }
  std::size_t pending_rx() const noexcept { return rx_.size(); }
  std::size_t pending_tx() const noexcept { return tx_.size(); }

 private:
  FrameRing<RxFrames> rx_;
  FrameRing<TxFrames> tx_;
  hal::ErrorState state_ = hal::ErrorState::error_active;
  bool fd_enabled_ = true;
  std::uint32_t rx_overruns_ = 0;
};

}  // namespace pvg::cortexm
