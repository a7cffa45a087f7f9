#include "pvg/cortexm/board_io.hpp"
#include "pvg/stm32g4/board_hal.hpp"
#include "pvg/stm32g4/clock_tree.hpp"

namespace pvg::stm32g4 {
namespace {

constexpr std::uint32_t kBaud = 115'200;

// Pin `pin` of port A to alternate function `af`, very high speed.
void alternate(std::uint32_t pin, std::uint32_t af) noexcept {
  const std::uint32_t a = gpio::kPortA;
  mmio(a + gpio::kModer) = (mmio(a + gpio::kModer) & ~(3u << (2 * pin))) | (2u << (2 * pin));
  mmio(a + gpio::kOspeedr) |= 3u << (2 * pin);
  const std::uint32_t afr = a + (pin < 8 ? gpio::kAfrl : gpio::kAfrh);
  const std::uint32_t shift = 4 * (pin % 8);
  mmio(afr) = (mmio(afr) & ~(0xFu << shift)) | (af << shift);
}

void usart_put(char c) noexcept {
  while ((mmio(usart2::kIsr) & usart2::kTxe) == 0) {
  }
  mmio(usart2::kTdr) = static_cast<std::uint8_t>(c);
}

}  // namespace

void configure_peripherals() noexcept {
  mmio(rcc::kAhb2enr) |= rcc::kGpioaEn;
  mmio(rcc::kApb1enr1) |= rcc::kTim2En | rcc::kUsart2En | rcc::kFdcanEn;
  read_back(rcc::kApb1enr1);
  alternate(2, 7);   // PA2 USART2_TX → ST-LINK VCP
  alternate(3, 7);   // PA3 USART2_RX
  alternate(11, 9);  // PA11 FDCAN1_RX
  alternate(12, 9);  // PA12 FDCAN1_TX
  mmio(usart2::kBrr) = (kPclk1Hz + kBaud / 2) / kBaud;  // 1476: 115 176 baud, −0.02 %
  mmio(usart2::kCr1) = usart2::kTe | usart2::kRe | usart2::kUe;
  mmio(tim2::kPsc) = kPclk1Hz / 1'000'000 - 1;  // 1 MHz
  mmio(tim2::kArr) = 0xFFFF'FFFFu;
  mmio(tim2::kEgr) = tim2::kUg;                  // load the prescaler now
  mmio(tim2::kCr1) = tim2::kCen;
  mmio(dwt::kDemcr) |= dwt::kTraceEnable;
  mmio(dwt::kCyccnt) = 0;
  mmio(dwt::kCtrl) |= dwt::kCycleCounterEnable;
}

void IwdgWatchdog::start(std::uint32_t timeout_us) noexcept {
  std::uint32_t ms = (timeout_us + 999) / 1000;
  if (ms < 1) ms = 1;
  if (ms > 4095) ms = 4095;
  mmio(iwdg::kKr) = iwdg::kStart;  // starts the LSI and the counter
  mmio(iwdg::kKr) = iwdg::kUnlock;
  mmio(iwdg::kPr) = 3;             // /32: 1 kHz from the 32 kHz LSI
  mmio(iwdg::kRlr) = ms;
  while ((mmio(iwdg::kSr) & 7u) != 0) {  // PVU, RVU, WVU: the values reached the LSI domain
  }
  mmio(iwdg::kKr) = iwdg::kReload;
}

void UsartLog::put(char c) noexcept {
  if (head_ - tail_ == kCapacity) {
    ++dropped_;
    return;
  }
  ring_[head_++ & (kCapacity - 1)] = c;
}

void UsartLog::write(hal::LogLevel level, std::string_view message) noexcept {
  for (const char* p = to_string(level); *p != '\0'; ++p) put(*p);
  put(':');
  put(' ');
  for (char c : message) put(c);
  put('\r');
  put('\n');
}

void UsartLog::drain() noexcept {
  while (tail_ != head_ && (mmio(usart2::kIsr) & usart2::kTxe) != 0) {
    mmio(usart2::kTdr) = static_cast<std::uint8_t>(ring_[tail_++ & (kCapacity - 1)]);
  }
}

}  // namespace pvg::stm32g4

// The runtime's console and fault report (board_io.hpp): blocking writes to USART2, and
// an end that waits for the last byte and resets the part (no debugger to stop at).
namespace pvg::cortexm {

void board_write(const char* text) noexcept {
  for (; *text != '\0'; ++text) {
    if (*text == '\n') stm32g4::usart_put('\r');
    stm32g4::usart_put(*text);
  }
}

void board_exit(int status) noexcept {
  using namespace stm32g4;
  char digits[4] = {static_cast<char>('0' + (status / 100) % 10), static_cast<char>('0' + (status / 10) % 10),
                    static_cast<char>('0' + status % 10), '\0'};
  board_write("pvg: exit status ");
  board_write(digits);
  board_write(", resetting\n");
  while ((mmio(usart2::kIsr) & usart2::kTc) == 0) {
  }
  mmio(scb::kAircr) = scb::kSystemReset;
  for (;;) {
  }
}

}  // namespace pvg::cortexm
