// The firmware's image path does not touch the heap: validating, loading, configuring
// the engine, booting from A/B slots and a whole update, with every global operator new
// counted. The flash is a fixed array here (the simulated NOR flash keeps a log on the
// heap), which also shows how little a board's hal::Flash needs.
#include <gtest/gtest.h>

#include <array>
#include <atomic>
#include <cstdlib>
#include <new>

#include "pvg/image/slots.hpp"
#include "pvg/image/validate.hpp"
#include "support/synthetic_image.hpp"

namespace {
std::atomic<long> g_news{0};
std::atomic<bool> g_counting{false};
void* counted(std::size_t n) {
  if (g_counting.load()) g_news.fetch_add(1);
  if (void* p = std::malloc(n == 0 ? 1 : n)) return p;
  throw std::bad_alloc();
}
}  // namespace

void* operator new(std::size_t n) { return counted(n); }
void* operator new[](std::size_t n) { return counted(n); }
void operator delete(void* p) noexcept { std::free(p); }
void operator delete[](void* p) noexcept { std::free(p); }
void operator delete(void* p, std::size_t) noexcept { std::free(p); }
void operator delete[](void* p, std::size_t) noexcept { std::free(p); }

namespace pvg::test {
namespace {

using L = DefaultLimits;

// A NOR flash in a static array: 8 sectors of 2 KiB, byte-programmable.
class ArrayFlash final : public hal::Flash {
 public:
  static constexpr std::uint32_t kSector = 2048, kSectors = 8;
  ArrayFlash() { bytes_.fill(0xFF); }
  hal::FlashGeometry geometry() const noexcept override { return {kSector, kSectors, 1, 0xFF}; }
  hal::FlashStatus read(std::uint32_t at, std::span<std::uint8_t> out) noexcept override {
    if (at > bytes_.size() || out.size() > bytes_.size() - at) return hal::FlashStatus::out_of_range;
    std::copy_n(bytes_.begin() + at, out.size(), out.begin());
    return hal::FlashStatus::ok;
  }
  hal::FlashStatus erase_sector(std::uint32_t s) noexcept override {
    if (s >= kSectors) return hal::FlashStatus::bad_sector;
    std::fill_n(bytes_.begin() + s * kSector, kSector, 0xFF);
    return hal::FlashStatus::ok;
  }
  hal::FlashStatus program(std::uint32_t at, std::span<const std::uint8_t> data) noexcept override {
    if (at > bytes_.size() || data.size() > bytes_.size() - at) return hal::FlashStatus::out_of_range;
    for (std::size_t i = 0; i < data.size(); ++i) {
      if (bytes_[at + i] != 0xFF) return hal::FlashStatus::not_erased;
    }
    std::copy(data.begin(), data.end(), bytes_.begin() + at);
    return hal::FlashStatus::ok;
  }

 private:
  std::array<std::uint8_t, kSector * kSectors> bytes_{};
};

TEST(ImageNoAllocation, ValidateLoadConfigureBootAndUpdate) {
  const std::vector<std::uint8_t> first = make_synthetic({.guides = 3, .gaussians = 4, .sequence = 1}).encode();
  const std::vector<std::uint8_t> second = make_synthetic({.guides = 2, .gaussians = 6, .sequence = 2}).encode();
  static image::ImageModel<L> model;
  static GuideEngine<float, L> engine;
  static ArrayFlash flash;
  image::ImageSlots<L> slots(flash, image::split_in_halves(flash.geometry()));

  g_news = 0;
  g_counting = true;
  const bool checked = image::check_image<L>(first).ok();
  const bool loaded = image::load_image<L>(first, model).ok();
  const bool configured = model.configure(engine) == Status::ok;
  const bool nothing_yet = !slots.boot(model).ok();
  const bool installed = slots.install(first).ok();
  const bool booted = slots.boot(model).ok();
  const bool updated = slots.install(second).ok();
  const bool rebooted = slots.boot(model).ok() && slots.running_sequence() == 2;
  g_counting = false;

  EXPECT_TRUE(checked && loaded && configured && nothing_yet && installed && booted && updated && rebooted);
  EXPECT_EQ(g_news.load(), 0) << "operator new calls on the firmware's image path";
}

TEST(ImageNoAllocation, TheCounterSeesAllocations) {
  static std::vector<int>* volatile sink = nullptr;  // escapes, so the allocation cannot be elided
  g_news = 0;
  g_counting = true;
  sink = new std::vector<int>(100);
  g_counting = false;
  delete sink;
  EXPECT_GE(g_news.load(), 2);
}

}  // namespace
}  // namespace pvg::test
