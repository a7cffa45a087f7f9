// A register-level MODEL of one STM32G4 FDCAN instance, for running the driver's logic on
// the host. It is not the hardware and not a simulation of the CAN protocol. It follows
// RM0440's rules for what the driver relies on:
//   - CCCR.INIT/CCE: the protected registers (NBTP, DBTP, TDCR, RXGFC, TXBC, TEST) take
//     writes only while both are set; other writes are dropped and counted;
//   - the TX FIFO (3 buffers, FIFO mode): TXFQS's free level, put and get indices;
//     TXBAR adds a request for a buffer; transmit() sends the oldest pending buffer (the
//     element decoded from message RAM) and frees it;
//   - RX FIFO 0/1 (3 elements, blocking mode): deliver() runs acceptance filtering over
//     the first LSS standard filter elements in message RAM, then RXGFC's ANFS; stores the
//     element at the put index, or sets RFnL when full; RXFnA frees up to the index written;
//   - IR flags set by those events, write 1 to clear; PSR/ECR set by the test; bus-off sets INIT.
// Not modelled: bit timing on the wire, arbitration, error frames and the counters'
// arithmetic, timestamps, the TX event FIFO, extended-ID filtering, priority filter actions,
// the RAM watchdog, clock stop, test modes and the interrupt controller.
#pragma once

#include <array>
#include <cstdint>
#include <deque>
#include <vector>

#include "pvg/stm32g4/fdcan_message_ram.hpp"
#include "pvg/stm32g4/fdcan_registers.hpp"

namespace pvg::stm32g4::fdcan::test {

class FdcanModel {
 public:
  FdcanModel() { reg(Reg::cccr) = cccr::kInit; reg(Reg::dbtp) = 0x0000'0A33; reg(Reg::nbtp) = 0x0600'0A03; }

  // --- the Bus the driver uses
  std::uint32_t read(Reg r) {
    ++reads;
    switch (r) {
      case Reg::txfqs: {
        const auto pending = static_cast<std::uint32_t>(tx_order_.size());
        return (3 - pending) | (tx_get_ << 8) | (tx_put_ << 16) | (pending == 3 ? 1u << 21 : 0u);
      }
      case Reg::rxf0s: return rx_status(0);
      case Reg::rxf1s: return rx_status(1);
      default: return reg(r);
    }
  }
  void write(Reg r, std::uint32_t v) {
    switch (r) {
      case Reg::cccr: {
        std::uint32_t next = v & 0xFFFFu;
        if ((v & cccr::kInit) == 0) next &= ~cccr::kCce;  // CCE clears with INIT (RM0440 44.4.7)
        reg(r) = next;
        return;
      }
      case Reg::nbtp: case Reg::dbtp: case Reg::tdcr: case Reg::rxgfc: case Reg::txbc: case Reg::test:
        if (!configurable()) {
          ++protected_write_dropped;
          return;
        }
        reg(r) = v;
        return;
      case Reg::ir: reg(r) &= ~v; return;  // write 1 to clear
      case Reg::txbar: add_requests(v); return;
      case Reg::rxf0a: acknowledge(0, v & 3u); return;
      case Reg::rxf1a: acknowledge(1, v & 3u); return;
      default: reg(r) = v;
    }
  }
  std::uint32_t ram_read(std::uint32_t offset) { return ram_.at(offset / 4); }
  void ram_write(std::uint32_t offset, std::uint32_t v) { ram_.at(offset / 4) = v; }

  // --- the test's side
  bool configurable() const { return (regs_[idx(Reg::cccr)] & (cccr::kInit | cccr::kCce)) == (cccr::kInit | cccr::kCce); }
  bool running() const { return (regs_[idx(Reg::cccr)] & cccr::kInit) == 0; }

  // The oldest pending TX buffer goes on the bus: its element as the driver wrote it.
  bool transmit(Element& sent) {
    if (tx_order_.empty() || !running()) return false;
    const std::uint32_t b = tx_order_.front();
    tx_order_.pop_front();
    for (std::size_t w = 0; w < kElementWords; ++w) sent[w] = ram_[(kTxBufferOffset + kElementBytes * b) / 4 + w];
    reg(Reg::txbto) |= 1u << b;
    reg(Reg::txbrp) &= ~(1u << b);
    reg(Reg::ir) |= ir::kTc;
    tx_get_ = tx_order_.empty() ? tx_put_ : tx_order_.front();
    return true;
  }

  // A frame from the bus (an RX element as the hardware writes it: R0, R1, data).
  // Returns the FIFO it went to, or -1 when rejected or lost.
  int deliver(const Element& element) {
    if (!running()) return -1;
    const bool extended = (element[0] & (1u << 30)) != 0;
    const std::uint32_t id = extended ? element[0] & 0x1FFF'FFFFu : (element[0] >> 18) & 0x7FFu;
    int fifo = -1;
    std::uint32_t filter_index = 0;
    bool non_matching = false;
    const std::uint32_t g = reg(Reg::rxgfc);
    if (!extended) {
      const std::uint32_t lss = get(g, 16, 5);
      for (std::uint32_t i = 0; i < lss && fifo < 0; ++i) {
        if (const auto a = standard_filter_match(ram_[(kStandardFilterOffset / 4) + i], id)) {
          if (*a == FilterAction::reject) return -1;
          fifo = *a == FilterAction::fifo0 ? 0 : 1;
          filter_index = i;
        }
      }
      if (fifo < 0) {
        const std::uint32_t anfs = get(g, 4, 2);
        if (anfs >= 2) return -1;
        fifo = static_cast<int>(anfs);
        non_matching = true;
      }
    } else {
      const std::uint32_t anfe = get(g, 2, 2);
      if (anfe >= 2) return -1;
      fifo = static_cast<int>(anfe);
      non_matching = true;
    }
    Rx& q = rx_[static_cast<std::size_t>(fifo)];
    if (q.fill == 3) {
      reg(Reg::ir) |= fifo == 0 ? ir::kRf0l : ir::kRf1l;
      q.lost = true;
      return -1;
    }
    const std::uint32_t base = ((fifo == 0 ? kRxFifo0Offset : kRxFifo1Offset) + kElementBytes * q.put) / 4;
    for (std::size_t w = 0; w < kElementWords; ++w) ram_[base + w] = element[w];
    ram_[base + 1] = (element[1] & 0x00FF'FFFFu) | (filter_index << 24) | (non_matching ? 1u << 31 : 0u);
    q.put = (q.put + 1) % 3;
    ++q.fill;
    reg(Reg::ir) |= fifo == 0 ? ir::kRf0n : ir::kRf1n;
    return fifo;
  }

  void set_bus_off() {
    reg(Reg::psr) |= psr::kBusOff;
    reg(Reg::cccr) |= cccr::kInit;  // RM0440: bus-off sets INIT
    reg(Reg::ir) |= ir::kBo;
  }
  void finish_recovery() { reg(Reg::psr) &= ~psr::kBusOff; }

  std::uint32_t& reg(Reg r) { return regs_[idx(r)]; }
  std::uint32_t protected_write_dropped = 0;
  std::uint64_t reads = 0;

 private:
  struct Rx {
    std::uint32_t fill = 0, get = 0, put = 0;
    bool lost = false;
  };
  static constexpr std::size_t idx(Reg r) { return static_cast<std::size_t>(r) / 4; }

  std::uint32_t rx_status(int fifo) const {
    const Rx& q = rx_[static_cast<std::size_t>(fifo)];
    return q.fill | (q.get << 8) | (q.put << 16) | (q.fill == 3 ? 1u << 24 : 0u) | (q.lost ? 1u << 25 : 0u);
  }
  void acknowledge(int fifo, std::uint32_t index) {
    Rx& q = rx_[static_cast<std::size_t>(fifo)];
    if (q.fill == 0) return;
    const std::uint32_t freed = (index + 3 - q.get) % 3 + 1;
    if (freed > q.fill) return;  // an index past the fill level is ignored
    q.fill -= freed;
    q.get = (index + 1) % 3;
  }
  void add_requests(std::uint32_t bits) {
    for (std::uint32_t b = 0; b < 3; ++b) {
      if ((bits & (1u << b)) == 0 || (reg(Reg::txbrp) & (1u << b)) != 0) continue;
      reg(Reg::txbrp) |= 1u << b;
      if (tx_order_.empty()) tx_get_ = b;
      tx_order_.push_back(b);
      tx_put_ = (b + 1) % 3;
    }
  }

  std::array<std::uint32_t, 0x104 / 4> regs_{};
  std::array<std::uint32_t, kMessageRamBytes / 4> ram_{};
  std::array<Rx, 2> rx_{};
  std::deque<std::uint32_t> tx_order_;
  std::uint32_t tx_get_ = 0, tx_put_ = 0;
};

}  // namespace pvg::stm32g4::fdcan::test
