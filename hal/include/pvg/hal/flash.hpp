// The flash a board sets aside for guide images: erased by sector, programmed, read.
//
// The contract is NOR flash's, the weakest common one:
//   - an erased sector reads as all `erased_value` (0xFF) bytes;
//   - program() only clears bits, and each cell may be programmed once per erase:
//     programming a cell that was programmed since its last erase is an error
//     (FlashStatus::not_erased) and changes nothing;
//   - program() addresses and lengths are multiples of `program_unit_bytes`;
//   - after a power failure an operation may be incomplete (a sector half erased, a
//     write missing its last bytes); callers that must survive that design for it
//     (see core/include/pvg/image/slots.hpp).
// Addresses are byte offsets from the start of this flash region, not bus addresses.
//
// Erasing takes milliseconds to seconds on real parts and stalls a CPU that executes from
// the same bank, so each operation also has a non-blocking form: start it, then poll it
// from idle time (the upload path does; boot and the slot commits keep the blocking one):
//   start_erase / start_program   busy while another operation is pending; otherwise
//                                 either an error at once (nothing started: the error the
//                                 blocking call would give) or ok (started)
//   poll_operation(now)           busy until the started operation ends, then its result
//                                 once (ok, power_lost, ...), then ok while idle
// The data of start_program must stay valid until the operation ended. While one is
// pending, read() and the blocking calls of an implementation that models the busy
// bank answer busy. The defaults here run the blocking call at start and report its
// result at the next poll: right for RAM, files and parts that block anyway.
#pragma once

#include <cstdint>
#include <span>

#include "pvg/hal/clock.hpp"

namespace pvg::hal {

enum class FlashStatus : std::uint8_t {
  ok = 0,
  out_of_range,    // address + length beyond the region
  bad_sector,      // sector index not below sector_count
  misaligned,      // program address or length not a multiple of program_unit_bytes
  not_erased,      // program over a cell already programmed since its last erase
  power_lost,      // the supply failed; nothing more happens until the board restarts
  hardware_fault,  // the device or its driver reported an error (timeout, protection, I/O)
  busy,            // a non-blocking operation is still in progress (start_erase / start_program)
};

constexpr const char* to_string(FlashStatus s) noexcept {
  switch (s) {
    case FlashStatus::ok: return "ok";
    case FlashStatus::out_of_range: return "address range beyond the flash region";
    case FlashStatus::bad_sector: return "no such sector";
    case FlashStatus::misaligned: return "program address or length not a multiple of the program unit";
    case FlashStatus::not_erased: return "program over a cell that is not erased";
    case FlashStatus::power_lost: return "power lost";
    case FlashStatus::hardware_fault: return "flash hardware fault";
    case FlashStatus::busy: return "flash busy with an operation in progress";
  }
  return "unknown flash status";
}

struct FlashGeometry {
  std::uint32_t sector_size_bytes = 0;   // erase granularity
  std::uint32_t sector_count = 0;
  std::uint32_t program_unit_bytes = 1;  // smallest programmable unit (1 on byte-wide NOR)
  std::uint8_t erased_value = 0xFF;      // what an erased byte reads as

  constexpr std::uint32_t size_bytes() const noexcept { return sector_size_bytes * sector_count; }
};

// Implemented by each target (targets/host: simulated NOR, file-backed flash).
// The app holds the board's one instance by reference; it is never deleted through
// this interface, hence the protected destructor.
class Flash {
 public:
  virtual FlashGeometry geometry() const noexcept = 0;
  // Copies out.size() bytes starting at `address`.
  virtual FlashStatus read(std::uint32_t address, std::span<std::uint8_t> out) noexcept = 0;
  // Sets every byte of sector `sector` to erased_value.
  virtual FlashStatus erase_sector(std::uint32_t sector) noexcept = 0;
  // Programs data.size() bytes starting at `address` (see the contract above).
  virtual FlashStatus program(std::uint32_t address, std::span<const std::uint8_t> data) noexcept = 0;

  // Non-blocking forms (see the top of this file).
  virtual FlashStatus start_erase(std::uint32_t sector, Micros now_us) noexcept {
    (void)now_us;
    if (pending_) return FlashStatus::busy;
    return completed(erase_sector(sector));
  }
  virtual FlashStatus start_program(std::uint32_t address, std::span<const std::uint8_t> data, Micros now_us) noexcept {
    (void)now_us;
    if (pending_) return FlashStatus::busy;
    return completed(program(address, data));
  }
  virtual FlashStatus poll_operation(Micros now_us) noexcept {
    (void)now_us;
    if (!pending_) return FlashStatus::ok;
    pending_ = false;
    return result_;
  }

 protected:
  // The default forms: the operation already ran; its result waits for the next poll.
  FlashStatus completed(FlashStatus result) noexcept {
    pending_ = true;
    result_ = result;
    return FlashStatus::ok;
  }

  Flash() = default;
  Flash(const Flash&) = default;
  Flash& operator=(const Flash&) = default;
  ~Flash() = default;

 private:
  bool pending_ = false;
  FlashStatus result_ = FlashStatus::ok;
};

}  // namespace pvg::hal
