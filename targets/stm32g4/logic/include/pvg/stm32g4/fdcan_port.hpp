// The FDCAN driver behind hal::Can. All register logic lives here, over a `Bus` that
// reads and writes 32-bit registers and message-RAM words:
//   struct Bus {
//     std::uint32_t read(Reg r);            void write(Reg r, std::uint32_t v);
//     std::uint32_t ram_read(std::uint32_t byte_offset);
//     void ram_write(std::uint32_t byte_offset, std::uint32_t v);
//   };
// On the board it is MMIO (fdcan_mmio.hpp); on the host, tests/stm32g4's register model.
//
//   configure()     INIT + CCE, bit timing, filters, FIFO mode, interrupts, then INIT off
//   send()          one frame into the TX FIFO at its put index (never waits)
//   on_interrupt()  drains RX FIFO 0 and 1 into the software queue, acknowledges them,
//                   starts bus-off recovery; the board calls it from the FDCAN IRQs
//   receive()       the oldest frame from the software queue
// The software queue is single-producer (the interrupt) single-consumer (the app loop).
#pragma once

#include <array>
#include <atomic>
#include <cstdint>

#include "pvg/hal/can.hpp"
#include "pvg/stm32g4/fdcan_bit_timing.hpp"
#include "pvg/stm32g4/fdcan_message_ram.hpp"
#include "pvg/stm32g4/fdcan_registers.hpp"

namespace pvg::stm32g4::fdcan {

struct StandardFilter {
  FilterType type = FilterType::range;
  FilterAction action = FilterAction::fifo0;
  std::uint32_t id1 = 0, id2 = hal::kMaxStandardId;
};
struct ExtendedFilter {
  FilterType type = FilterType::range;
  FilterAction action = FilterAction::fifo0;
  std::uint32_t id1 = 0, id2 = hal::kMaxExtendedId;
};

struct Config {
  BitTiming timing{};            // bit_timing(): NBTP, DBTP, TDCR
  bool fd = true;                // FD frames and bit-rate switching on (CCCR.FDOE, BRSE)
  std::array<StandardFilter, kStandardFilters> standard{};
  int standard_count = 0;        // filters in use (LSS)
  std::array<ExtendedFilter, kExtendedFilters> extended{};
  int extended_count = 0;        // LSE
  NonMatching standard_non_matching = NonMatching::reject;  // ANFS
  NonMatching extended_non_matching = NonMatching::reject;  // ANFE
  // Register reads INIT may take to be acknowledged (synchronised to the CAN clock).
  std::uint32_t init_poll_limit = 10'000;
};

enum class ConfigureError : std::uint8_t {
  ok = 0,
  bad_timing,     // config.timing.error is not ok
  too_many_filters,  // more than 28 standard or 8 extended
  init_timeout,   // CCCR.INIT or CCE never read back as written
};

// What the driver counts (into the app's status).
struct PortCounters {
  std::uint32_t received = 0;
  std::uint32_t remote_dropped = 0;   // remote frames (the HAL carries data frames only)
  std::uint32_t fifo_lost = 0;        // RFnL: the hardware FIFO was full
  std::uint32_t queue_overflow = 0;   // the software queue was full: the frame dropped
  std::uint32_t bus_off_events = 0;   // bus-off entered (each one started a recovery)
};

template <typename Bus, int QueueCapacity = 32>
class FdcanPort final : public hal::Can {
  static_assert(QueueCapacity >= 2 && (QueueCapacity & (QueueCapacity - 1)) == 0, "a power of two");

 public:
  explicit FdcanPort(Bus& bus) noexcept : bus_(&bus) {}

  ConfigureError configure(const Config& c) noexcept {
    if (c.timing.error != TimingError::ok) return ConfigureError::bad_timing;
    limit_ = c.init_poll_limit;
    if (c.standard_count < 0 || c.standard_count > kStandardFilters || c.extended_count < 0 ||
        c.extended_count > kExtendedFilters) {
      return ConfigureError::too_many_filters;
    }
    // RM0440 44.3.1: set INIT, wait until it reads back, then CCE: the protected
    // registers (bit timing, filters configuration, TXBC) accept writes only so.
    bus_->write(Reg::cccr, cccr::kInit);
    if (!wait_for(cccr::kInit)) return ConfigureError::init_timeout;
    bus_->write(Reg::cccr, cccr::kInit | cccr::kCce);
    if (!wait_for(cccr::kInit | cccr::kCce)) return ConfigureError::init_timeout;
    bus_->write(Reg::cccr, cccr::kInit | cccr::kCce | (c.fd ? cccr::kFdoe | cccr::kBrse : 0u));
    bus_->write(Reg::nbtp, c.timing.nbtp());
    bus_->write(Reg::dbtp, c.timing.dbtp());
    bus_->write(Reg::tdcr, c.timing.tdcr());
    for (std::uint32_t o = 0; o < kMessageRamBytes; o += 4) bus_->ram_write(o, 0);  // no stale elements
    for (int i = 0; i < c.standard_count; ++i) {
      const StandardFilter& f = c.standard[static_cast<std::size_t>(i)];
      bus_->ram_write(kStandardFilterOffset + 4u * static_cast<std::uint32_t>(i), standard_filter(f.type, f.action, f.id1, f.id2));
    }
    for (int i = 0; i < c.extended_count; ++i) {
      const ExtendedFilter& f = c.extended[static_cast<std::size_t>(i)];
      const auto w = extended_filter(f.type, f.action, f.id1, f.id2);
      bus_->ram_write(kExtendedFilterOffset + 8u * static_cast<std::uint32_t>(i), w[0]);
      bus_->ram_write(kExtendedFilterOffset + 8u * static_cast<std::uint32_t>(i) + 4, w[1]);
    }
    bus_->write(Reg::rxgfc, rxgfc(static_cast<unsigned>(c.standard_count), static_cast<unsigned>(c.extended_count),
                                  c.standard_non_matching, c.extended_non_matching, true, true));
    bus_->write(Reg::txbc, kTxbcFifoMode);
    bus_->write(Reg::ir, 0xFFFF'FFFFu);  // clear every flag
    bus_->write(Reg::ie, ir::kRf0n | ir::kRf0l | ir::kRf1n | ir::kRf1l | ir::kBo | ir::kEp);
    bus_->write(Reg::ile, 1u);  // interrupt line 0
    fd_ = c.fd;
    // Leave INIT: the core joins the bus after 11 recessive bits.
    bus_->write(Reg::cccr, c.fd ? cccr::kFdoe | cccr::kBrse : 0u);
    return wait_for_clear(cccr::kInit) ? ConfigureError::ok : ConfigureError::init_timeout;
  }

  hal::SendResult send(const hal::CanFrame& f) noexcept override {
    if (!hal::is_valid(f)) return hal::SendResult::invalid_frame;
    if (f.fd && !fd_) return hal::SendResult::fd_not_enabled;
    if ((bus_->read(Reg::psr) & psr::kBusOff) != 0) return hal::SendResult::bus_off;
    const TxFifoStatus s = decode_txfqs(bus_->read(Reg::txfqs));
    if (s.full || s.free_level == 0) return hal::SendResult::queue_full;
    const Element e = encode_tx(f);
    const std::uint32_t base = kTxBufferOffset + kElementBytes * s.put_index;
    for (std::size_t w = 0; w < 2u + (f.length + 3u) / 4u; ++w) bus_->ram_write(base + 4u * static_cast<std::uint32_t>(w), e[w]);
    bus_->write(Reg::txbar, 1u << s.put_index);
    return hal::SendResult::ok;
  }

  bool receive(hal::CanFrame& out) noexcept override {
    const std::uint32_t tail = tail_.load(std::memory_order_relaxed);
    if (tail == head_.load(std::memory_order_acquire)) return false;
    out = queue_[tail & (QueueCapacity - 1)];
    tail_.store(tail + 1, std::memory_order_release);
    return true;
  }

  hal::ErrorState error_state() noexcept override {
    const std::uint32_t p = bus_->read(Reg::psr);
    if ((p & psr::kBusOff) != 0) return hal::ErrorState::bus_off;
    if ((p & psr::kPassive) != 0) return hal::ErrorState::error_passive;
    return hal::ErrorState::error_active;
  }

  // The FDCAN interrupt (line 0): RX FIFOs drained, flags cleared, bus-off recovery.
  void on_interrupt() noexcept {
    const std::uint32_t flags = bus_->read(Reg::ir);
    bus_->write(Reg::ir, flags);  // write-1-to-clear what was seen
    if ((flags & (ir::kRf0l | ir::kRf1l)) != 0) {
      counters_.fifo_lost += ((flags & ir::kRf0l) != 0 ? 1u : 0u) + ((flags & ir::kRf1l) != 0 ? 1u : 0u);
    }
    drain(Reg::rxf0s, Reg::rxf0a, kRxFifo0Offset);
    drain(Reg::rxf1s, Reg::rxf1a, kRxFifo1Offset);
    if ((flags & ir::kBo) != 0 && (bus_->read(Reg::psr) & psr::kBusOff) != 0) {
      // Bus-off set CCCR.INIT (44.3.1). Clearing it starts the recovery ISO 11898-1
      // prescribes (128 occurrences of 11 recessive bits) and CiA 301 expects of a
      // node: it rejoins by itself, and the app sees bus_off until it has.
      ++counters_.bus_off_events;
      bus_->write(Reg::cccr, bus_->read(Reg::cccr) & ~(cccr::kInit | cccr::kCce));
    }
  }

  // hal::Can's view: TEC and REC from ECR (REC reads 128 once RP is set), and every frame
  // lost in a hardware FIFO or the software queue.
  hal::CanErrorCounters error_counters() noexcept override {
    const ErrorCounters e = ecr();
    hal::CanErrorCounters c;
    c.known = true;
    c.transmit_errors = e.transmit;
    c.receive_errors = e.receive_passive ? std::uint8_t{128} : e.receive;
    c.rx_lost = counters_.fifo_lost + counters_.queue_overflow;
    return c;
  }
  ErrorCounters ecr() noexcept { return decode_ecr(bus_->read(Reg::ecr)); }
  const PortCounters& counters() const noexcept { return counters_; }

 private:
  bool wait_for(std::uint32_t bits) noexcept {
    for (std::uint32_t i = 0; i < limit_; ++i) {
      if ((bus_->read(Reg::cccr) & bits) == bits) return true;
    }
    return false;
  }
  bool wait_for_clear(std::uint32_t bits) noexcept {
    for (std::uint32_t i = 0; i < limit_; ++i) {
      if ((bus_->read(Reg::cccr) & bits) == 0) return true;
    }
    return false;
  }

  void drain(Reg status, Reg acknowledge, std::uint32_t fifo_offset) noexcept {
    for (;;) {
      const RxFifoStatus s = decode_rxfs(bus_->read(status));
      if (s.fill_level == 0) return;
      Element e{};
      const std::uint32_t base = fifo_offset + kElementBytes * s.get_index;
      e[0] = bus_->ram_read(base);
      e[1] = bus_->ram_read(base + 4);
      const std::uint32_t dlc = (e[1] >> 16) & 0xFu;
      const std::uint32_t words = (length_of(dlc, (e[1] & (1u << 21)) != 0) + 3u) / 4u;
      for (std::uint32_t w = 0; w < words; ++w) e[2 + w] = bus_->ram_read(base + 8 + 4 * w);
      bus_->write(acknowledge, s.get_index);  // frees this element (and any before it)
      const auto frame = decode_rx(e);
      if (!frame) {
        ++counters_.remote_dropped;
        continue;
      }
      const std::uint32_t head = head_.load(std::memory_order_relaxed);
      if (head - tail_.load(std::memory_order_acquire) >= static_cast<std::uint32_t>(QueueCapacity)) {
        ++counters_.queue_overflow;
        continue;
      }
      queue_[head & (QueueCapacity - 1)] = *frame;
      head_.store(head + 1, std::memory_order_release);
      ++counters_.received;
    }
  }

  Bus* bus_;
  bool fd_ = false;
  std::uint32_t limit_ = Config{}.init_poll_limit;
  std::array<hal::CanFrame, QueueCapacity> queue_{};
  std::atomic<std::uint32_t> head_{0};  // written by the interrupt
  std::atomic<std::uint32_t> tail_{0};  // written by the app
  PortCounters counters_{};
};

}  // namespace pvg::stm32g4::fdcan
