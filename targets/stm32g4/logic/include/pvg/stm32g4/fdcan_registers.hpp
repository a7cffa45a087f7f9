// The FDCAN registers of the STM32G4 that the driver uses: offsets from an instance's
// base and their fields, from RM0440 (rev. 8), section 44.4 "FDCAN registers". Facts from
// the manual, written out here; no vendor header is used.
#pragma once

#include <cstdint>

namespace pvg::stm32g4::fdcan {

// Instance bases and the message RAM (RM0440, 2.2.2 memory map; 44.3.3 message RAM).
inline constexpr std::uint32_t kFdcan1Base = 0x4000'6400;
inline constexpr std::uint32_t kFdcan2Base = 0x4000'6800;
inline constexpr std::uint32_t kFdcan3Base = 0x4000'6C00;
inline constexpr std::uint32_t kMessageRamBase = 0x4000'A400;  // FDCAN1's; each next instance +0x400

// Register offsets [bytes].
enum class Reg : std::uint32_t {
  crel = 0x000,   // core release
  endn = 0x004,   // endian: reads 0x87654321
  dbtp = 0x00C,   // data bit timing and prescaler
  test = 0x010,
  cccr = 0x018,   // CC control
  nbtp = 0x01C,   // nominal bit timing and prescaler
  tscc = 0x020,   // timestamp counter configuration
  ecr = 0x040,    // error counters
  psr = 0x044,    // protocol status
  tdcr = 0x048,   // transmitter delay compensation
  ir = 0x050,     // interrupt flags (write 1 to clear)
  ie = 0x054,     // interrupt enable
  ils = 0x058,    // interrupt line select
  ile = 0x05C,    // interrupt line enable
  rxgfc = 0x080,  // global filter configuration
  xidam = 0x084,  // extended ID and mask
  rxf0s = 0x090,  // RX FIFO 0 status
  rxf0a = 0x094,  // RX FIFO 0 acknowledge
  rxf1s = 0x098,
  rxf1a = 0x09C,
  txbc = 0x0C0,   // TX buffer configuration
  txfqs = 0x0C4,  // TX FIFO/queue status
  txbrp = 0x0C8,  // TX buffer request pending
  txbar = 0x0CC,  // TX buffer add request
  txbcr = 0x0D0,  // TX buffer cancellation request
  txbto = 0x0D4,  // TX buffer transmission occurred
  txefs = 0x0E4,  // TX event FIFO status
  txefa = 0x0E8,  // TX event FIFO acknowledge
  ckdiv = 0x100,  // kernel clock divider (FDCAN1 only; common to all instances)
};

constexpr std::uint32_t field(std::uint32_t value, unsigned shift, unsigned bits) noexcept {
  return (value & ((1u << bits) - 1u)) << shift;
}
constexpr std::uint32_t get(std::uint32_t reg, unsigned shift, unsigned bits) noexcept {
  return (reg >> shift) & ((1u << bits) - 1u);
}

// CCCR (44.4.7).
namespace cccr {
inline constexpr std::uint32_t kInit = 1u << 0;   // initialisation: the CAN core is stopped
inline constexpr std::uint32_t kCce = 1u << 1;    // configuration change enable (with INIT)
inline constexpr std::uint32_t kAsm = 1u << 2;    // restricted operation
inline constexpr std::uint32_t kCsa = 1u << 3;    // clock stop acknowledge
inline constexpr std::uint32_t kCsr = 1u << 4;    // clock stop request
inline constexpr std::uint32_t kMon = 1u << 5;    // bus monitoring
inline constexpr std::uint32_t kDar = 1u << 6;    // disable automatic retransmission
inline constexpr std::uint32_t kTest = 1u << 7;
inline constexpr std::uint32_t kFdoe = 1u << 8;   // FD operation enable
inline constexpr std::uint32_t kBrse = 1u << 9;   // bit-rate switching enable
inline constexpr std::uint32_t kPxhd = 1u << 12;  // protocol exception handling disable
inline constexpr std::uint32_t kTxp = 1u << 14;   // pause between transmissions
}  // namespace cccr

// PSR (44.4.14): BO, EW, EP and the last error codes.
namespace psr {
inline constexpr std::uint32_t kBusOff = 1u << 7;
inline constexpr std::uint32_t kWarning = 1u << 6;
inline constexpr std::uint32_t kPassive = 1u << 5;
constexpr std::uint32_t last_error_code(std::uint32_t r) noexcept { return get(r, 0, 3); }       // LEC
constexpr std::uint32_t data_last_error_code(std::uint32_t r) noexcept { return get(r, 8, 3); }  // DLEC
inline constexpr std::uint32_t kNoChange = 7;  // LEC/DLEC: no bus event since the last read
}  // namespace psr

// ECR (44.4.13).
struct ErrorCounters {
  std::uint8_t transmit = 0;  // TEC
  std::uint8_t receive = 0;   // REC (7 bits)
  bool receive_passive = false;  // RP: REC reached 128
  std::uint8_t logging = 0;   // CEL: errors since the last read (saturates at 255)
};
constexpr ErrorCounters decode_ecr(std::uint32_t r) noexcept {
  return {static_cast<std::uint8_t>(get(r, 0, 8)), static_cast<std::uint8_t>(get(r, 8, 7)), get(r, 15, 1) != 0,
          static_cast<std::uint8_t>(get(r, 16, 8))};
}

// IR / IE interrupt bits used (44.4.16).
namespace ir {
inline constexpr std::uint32_t kRf0n = 1u << 0;  // RX FIFO 0 new message
inline constexpr std::uint32_t kRf0f = 1u << 1;  // RX FIFO 0 full
inline constexpr std::uint32_t kRf0l = 1u << 2;  // RX FIFO 0 message lost
inline constexpr std::uint32_t kRf1n = 1u << 3;
inline constexpr std::uint32_t kRf1f = 1u << 4;
inline constexpr std::uint32_t kRf1l = 1u << 5;
inline constexpr std::uint32_t kTc = 1u << 7;    // transmission completed
inline constexpr std::uint32_t kEp = 1u << 23;   // error passive changed
inline constexpr std::uint32_t kEw = 1u << 24;   // warning status changed
inline constexpr std::uint32_t kBo = 1u << 25;   // bus-off status changed
}  // namespace ir

// RXGFC (44.4.20): LSS/LSE the number of standard/extended filter elements in use,
// ANFS/ANFE what happens to frames no filter matched.
enum class NonMatching : std::uint32_t { fifo0 = 0, fifo1 = 1, reject = 2 };
constexpr std::uint32_t rxgfc(unsigned standard_filters, unsigned extended_filters, NonMatching standard,
                              NonMatching extended, bool reject_remote_standard, bool reject_remote_extended) noexcept {
  return field(extended_filters, 24, 4) | field(standard_filters, 16, 5) | field(static_cast<std::uint32_t>(standard), 4, 2) |
         field(static_cast<std::uint32_t>(extended), 2, 2) | (reject_remote_standard ? 2u : 0u) |
         (reject_remote_extended ? 1u : 0u);
}

// RXFnS (44.4.23): fill level, get and put indices, full, message lost.
struct RxFifoStatus {
  std::uint32_t fill_level = 0;  // FnFL: elements stored (0..3)
  std::uint32_t get_index = 0;   // FnGI: the oldest element
  std::uint32_t put_index = 0;   // FnPI: where the next one goes
  bool full = false;             // FnF
  bool message_lost = false;     // RFnL: a frame arrived while full (FIFO in blocking mode)
};
constexpr RxFifoStatus decode_rxfs(std::uint32_t r) noexcept {
  return {get(r, 0, 4), get(r, 8, 2), get(r, 16, 2), get(r, 24, 1) != 0, get(r, 25, 1) != 0};
}

// TXFQS (44.4.27): free level, get and put indices, full.
struct TxFifoStatus {
  std::uint32_t free_level = 0;  // TFFL: free elements (0..3)
  std::uint32_t get_index = 0;   // TFGI
  std::uint32_t put_index = 0;   // TFQPI: the buffer the next frame is written to
  bool full = false;             // TFQF
};
constexpr TxFifoStatus decode_txfqs(std::uint32_t r) noexcept {
  return {get(r, 0, 3), get(r, 8, 2), get(r, 16, 2), get(r, 21, 1) != 0};
}

// TXBC (44.4.26): TFQM 0 = FIFO mode (frames leave in the order written).
inline constexpr std::uint32_t kTxbcFifoMode = 0;

}  // namespace pvg::stm32g4::fdcan
