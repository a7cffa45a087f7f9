#include "pvg/target_host/simulated_nor_flash.hpp"

#include <stdexcept>

namespace pvg::target_host {

namespace {
const hal::FlashGeometry& checked(const hal::FlashGeometry& g) {
  if (const std::string why = NorCells::check_geometry(g); !why.empty()) throw std::invalid_argument(why);
  return g;
}
}  // namespace

SimulatedNorFlash::SimulatedNorFlash(const hal::FlashGeometry& geometry)
    : cells_(checked(geometry)), erase_counts_(geometry.sector_count, 0) {}

void SimulatedNorFlash::cut_power_after(std::uint64_t operations, PowerCut kind) {
  if (operations == 0) throw std::invalid_argument("cut_power_after: count operations from 1");
  cut_at_ = operations_ + operations;
  cut_kind_ = kind;
}

void SimulatedNorFlash::power_on() noexcept {
  powered_ = true;
  cut_at_.reset();
}

std::uint32_t SimulatedNorFlash::erase_count(std::uint32_t sector) const noexcept {
  return sector < erase_counts_.size() ? erase_counts_[sector] : 0;
}

bool SimulatedNorFlash::count_and_check_cut(FlashOperation op) noexcept {
  ++operations_;
  log_.push_back(op);
  if (cut_at_ && operations_ == *cut_at_) {
    powered_ = false;
    cut_at_.reset();
    return true;
  }
  return false;
}

hal::FlashStatus SimulatedNorFlash::read(std::uint32_t address, std::span<std::uint8_t> out) noexcept {
  if (!powered_) return hal::FlashStatus::power_lost;
  if (pending_) return hal::FlashStatus::busy;
  const bool cut = count_and_check_cut(
      {FlashOperation::Kind::read, address, static_cast<std::uint32_t>(out.size())});
  if (cut && cut_kind_ == PowerCut::torn) return hal::FlashStatus::power_lost;
  const hal::FlashStatus s = cells_.check_read(address, out.size());
  if (s != hal::FlashStatus::ok) return s;
  if (!ecc_bad_.empty() && !out.empty()) {
    const std::uint32_t unit = cells_.geometry().program_unit_bytes;
    for (std::uint32_t u = address / unit; u <= (address + static_cast<std::uint32_t>(out.size()) - 1) / unit; ++u) {
      if (ecc_bad_[u]) return hal::FlashStatus::hardware_fault;  // a detected double error: no data
    }
  }
  cells_.read(address, out);
  return s;
}

void SimulatedNorFlash::mark_units(std::uint32_t address, std::uint32_t length, bool bad) noexcept {
  if (ecc_bad_.empty() || length == 0) return;
  const std::uint32_t unit = cells_.geometry().program_unit_bytes;
  for (std::uint32_t u = address / unit; u <= (address + length - 1) / unit; ++u) ecc_bad_[u] = bad;
}

hal::FlashStatus SimulatedNorFlash::erase_sector(std::uint32_t sector) noexcept {
  if (pending_ && powered_) return hal::FlashStatus::busy;
  return erase_now(sector);
}

hal::FlashStatus SimulatedNorFlash::erase_now(std::uint32_t sector) noexcept {
  if (!powered_) return hal::FlashStatus::power_lost;
  const std::uint32_t size = cells_.geometry().sector_size_bytes;
  const bool cut = count_and_check_cut({FlashOperation::Kind::erase, sector * size, size});
  const hal::FlashStatus s = cells_.check_erase(sector);
  if (s != hal::FlashStatus::ok) return s;
  ++erase_counts_[sector];
  if (cut && cut_kind_ == PowerCut::torn) {
    cells_.erase(sector, size / 2);
    mark_units(sector * size, size, true);
    return hal::FlashStatus::power_lost;
  }
  cells_.erase(sector, size);
  mark_units(sector * size, size, false);
  return hal::FlashStatus::ok;
}

hal::FlashStatus SimulatedNorFlash::program(std::uint32_t address, std::span<const std::uint8_t> data) noexcept {
  if (pending_ && powered_) return hal::FlashStatus::busy;
  return program_now(address, data);
}

hal::FlashStatus SimulatedNorFlash::program_now(std::uint32_t address, std::span<const std::uint8_t> data) noexcept {
  if (!powered_) return hal::FlashStatus::power_lost;
  const bool cut = count_and_check_cut(
      {FlashOperation::Kind::program, address, static_cast<std::uint32_t>(data.size())});
  const hal::FlashStatus s = cells_.check_program(address, data);
  if (s != hal::FlashStatus::ok) return s;
  const auto length = static_cast<std::uint32_t>(data.size());
  if (cut && cut_kind_ == PowerCut::torn) {
    cells_.program(address, data, data.empty() ? 0 : data.size() - 1);
    mark_units(address, length - (length > 0 ? 1 : 0), false);
    if (length > 0) mark_units(address + length - 1, 1, true);  // the unit cut off mid-way
    return hal::FlashStatus::power_lost;
  }
  cells_.program(address, data, data.size());
  mark_units(address, length, false);
  return hal::FlashStatus::ok;
}

hal::FlashStatus SimulatedNorFlash::start_erase(std::uint32_t sector, hal::Micros now_us) noexcept {
  if (!powered_) return hal::FlashStatus::power_lost;
  if (pending_) return hal::FlashStatus::busy;
  if (const hal::FlashStatus s = cells_.check_erase(sector); s != hal::FlashStatus::ok) return s;
  pending_ = Pending{FlashOperation::Kind::erase, sector, {}, now_us + timing_.sector_erase_us};
  return hal::FlashStatus::ok;
}

hal::FlashStatus SimulatedNorFlash::start_program(std::uint32_t address, std::span<const std::uint8_t> data,
                                                  hal::Micros now_us) noexcept {
  if (!powered_) return hal::FlashStatus::power_lost;
  if (pending_) return hal::FlashStatus::busy;
  if (const hal::FlashStatus s = cells_.check_program(address, data); s != hal::FlashStatus::ok) return s;
  const std::uint64_t units = data.size() / cells_.geometry().program_unit_bytes;
  pending_ = Pending{FlashOperation::Kind::program, address, data, now_us + units * timing_.program_unit_us};
  return hal::FlashStatus::ok;
}

hal::FlashStatus SimulatedNorFlash::poll_operation(hal::Micros now_us) noexcept {
  if (!pending_) return hal::FlashStatus::ok;
  if (powered_ && now_us < pending_->done_us) return hal::FlashStatus::busy;
  const Pending p = *pending_;
  pending_.reset();
  return p.kind == FlashOperation::Kind::erase ? erase_now(p.sector_or_address) : program_now(p.sector_or_address, p.data);
}

}  // namespace pvg::target_host
