// The host target's flashes against the HAL contract (hal/flash.hpp), and the simulated
// NOR flash's power cuts.
#include <gtest/gtest.h>

#include <filesystem>
#include <memory>
#include <type_traits>
#include <unistd.h>

#include "pvg/hal/flash.hpp"
#include "pvg/target_host/file_flash.hpp"
#include "pvg/target_host/simulated_nor_flash.hpp"

namespace pvg::target_host {
namespace {

using hal::FlashStatus;

// Compile-time conformance: both are complete implementations of the interface.
static_assert(std::is_base_of_v<hal::Flash, SimulatedNorFlash> && !std::is_abstract_v<SimulatedNorFlash>);
static_assert(std::is_base_of_v<hal::Flash, FileFlash> && !std::is_abstract_v<FileFlash>);

constexpr hal::FlashGeometry kGeometry{.sector_size_bytes = 256, .sector_count = 4, .program_unit_bytes = 4};

std::string temp_path(const std::string& stem) {
  return (std::filesystem::temp_directory_path() / (stem + "." + std::to_string(::getpid()) + ".flash")).string();
}

// ---- The contract, for every implementation ----
template <typename T>
struct Maker;
template <>
struct Maker<SimulatedNorFlash> {
  std::unique_ptr<SimulatedNorFlash> make() { return std::make_unique<SimulatedNorFlash>(kGeometry); }
};
template <>
struct Maker<FileFlash> {
  std::string path = temp_path("pvg-contract");
  std::unique_ptr<FileFlash> make() {
    std::filesystem::remove(path);
    std::string error;
    auto f = FileFlash::open(path, kGeometry, error);
    EXPECT_TRUE(f) << error;
    return f;
  }
  ~Maker() { std::filesystem::remove(path); }
};

template <typename T>
class FlashContract : public ::testing::Test {
 protected:
  Maker<T> maker;
};
using Implementations = ::testing::Types<SimulatedNorFlash, FileFlash>;
TYPED_TEST_SUITE(FlashContract, Implementations);

std::vector<std::uint8_t> read(hal::Flash& f, std::uint32_t at, std::size_t n) {
  std::vector<std::uint8_t> out(n);
  EXPECT_EQ(f.read(at, out), FlashStatus::ok);
  return out;
}

TYPED_TEST(FlashContract, StartsErasedAndReportsItsGeometry) {
  auto f = this->maker.make();
  ASSERT_TRUE(f);
  const hal::FlashGeometry g = f->geometry();
  EXPECT_EQ(g.size_bytes(), 1024u);
  EXPECT_EQ(g.program_unit_bytes, 4u);
  EXPECT_EQ(read(*f, 0, 1024), std::vector<std::uint8_t>(1024, 0xFF));
}

TYPED_TEST(FlashContract, ProgramsOncePerErase) {
  auto f = this->maker.make();
  const std::vector<std::uint8_t> data = {1, 2, 3, 4, 5, 6, 7, 8};
  ASSERT_EQ(f->program(256, data), FlashStatus::ok);
  EXPECT_EQ(read(*f, 256, 8), data);
  // Programming again, even to a value that only clears bits, needs an erase first.
  const std::vector<std::uint8_t> zeros(4, 0);
  EXPECT_EQ(f->program(256, zeros), FlashStatus::not_erased);
  EXPECT_EQ(read(*f, 256, 8), data) << "a refused program changes nothing";
  ASSERT_EQ(f->erase_sector(1), FlashStatus::ok);
  EXPECT_EQ(read(*f, 256, 256), std::vector<std::uint8_t>(256, 0xFF));
  EXPECT_EQ(f->program(256, zeros), FlashStatus::ok);
}

TYPED_TEST(FlashContract, EraseTouchesOnlyItsSector) {
  auto f = this->maker.make();
  const std::vector<std::uint8_t> data(8, 0x5A);
  ASSERT_EQ(f->program(252, data), FlashStatus::ok);  // across the sector 0 / 1 boundary
  ASSERT_EQ(f->erase_sector(0), FlashStatus::ok);
  EXPECT_EQ(read(*f, 252, 8), (std::vector<std::uint8_t>{0xFF, 0xFF, 0xFF, 0xFF, 0x5A, 0x5A, 0x5A, 0x5A}));
}

TYPED_TEST(FlashContract, RefusesBadRequests) {
  auto f = this->maker.make();
  std::vector<std::uint8_t> buf(8);
  EXPECT_EQ(f->read(1020, buf), FlashStatus::out_of_range);
  EXPECT_EQ(f->read(0xFFFFFFFCu, buf), FlashStatus::out_of_range);
  EXPECT_EQ(f->erase_sector(4), FlashStatus::bad_sector);
  const std::vector<std::uint8_t> four(4, 0);
  EXPECT_EQ(f->program(2, four), FlashStatus::misaligned);
  EXPECT_EQ(f->program(0, std::vector<std::uint8_t>(3, 0)), FlashStatus::misaligned);
  EXPECT_EQ(f->program(1024, four), FlashStatus::out_of_range);
  EXPECT_EQ(read(*f, 0, 1024), std::vector<std::uint8_t>(1024, 0xFF));
}

// The non-blocking form completes on every implementation: started, then its result
// once from poll_operation, then nothing pending.
TYPED_TEST(FlashContract, NonBlockingOperationsReportTheirResultOnce) {
  auto f = this->maker.make();
  const std::vector<std::uint8_t> data = {1, 2, 3, 4};
  ASSERT_EQ(f->start_program(8, data, 0), FlashStatus::ok);
  FlashStatus s = FlashStatus::busy;
  for (hal::Micros t = 0; s == FlashStatus::busy && t < 1'000'000; t += 10) s = f->poll_operation(t);
  EXPECT_EQ(s, FlashStatus::ok);
  EXPECT_EQ(f->poll_operation(1'000'000), FlashStatus::ok) << "nothing pending";
  EXPECT_EQ(read(*f, 8, 4), data);
  // Programmed twice: refused, at start or at the poll.
  const FlashStatus again = f->start_program(8, data, 0);
  EXPECT_EQ(again == FlashStatus::ok ? f->poll_operation(1'000'000) : again, FlashStatus::not_erased);
}

// ---- Simulated NOR: timing of the non-blocking form ----
TEST(SimulatedNorFlash, AStartedEraseTakesItsTimeAndBusiesTheBank) {
  SimulatedNorFlash f(kGeometry);
  f.set_timing({25'000, 90});
  const std::vector<std::uint8_t> data = {1, 2, 3, 4};
  ASSERT_EQ(f.program(0, data), FlashStatus::ok);  // blocking: no time
  ASSERT_EQ(f.start_erase(0, 1'000), FlashStatus::ok);
  std::vector<std::uint8_t> buf(4);
  EXPECT_EQ(f.poll_operation(25'999), FlashStatus::busy);
  EXPECT_EQ(f.read(0, buf), FlashStatus::busy) << "the bank is busy";
  EXPECT_EQ(f.program(4, data), FlashStatus::busy);
  EXPECT_EQ(f.start_program(4, data, 2'000), FlashStatus::busy) << "one operation at a time";
  EXPECT_EQ(f.contents()[0], 1) << "not erased before its time";
  EXPECT_EQ(f.poll_operation(26'000), FlashStatus::ok);
  EXPECT_EQ(read(f, 0, 4), std::vector<std::uint8_t>(4, 0xFF));
  EXPECT_EQ(f.erase_count(0), 1u);
}

TEST(SimulatedNorFlash, AStartedProgramTakesItsTimePerUnit) {
  SimulatedNorFlash f(kGeometry);  // 4-byte program units
  f.set_timing(kMcuFlashTiming);
  const std::vector<std::uint8_t> data(16, 0x5A);
  ASSERT_EQ(f.start_program(16, data, 0), FlashStatus::ok);
  EXPECT_EQ(f.poll_operation(4 * 90 - 1), FlashStatus::busy);
  EXPECT_EQ(f.poll_operation(4 * 90), FlashStatus::ok);
  EXPECT_EQ(read(f, 16, 16), data);
}

// A request the blocking call would refuse is refused at start: nothing is pending.
TEST(SimulatedNorFlash, AStartRefusesWhatTheBlockingCallWould) {
  SimulatedNorFlash f(kGeometry);
  f.set_timing(kMcuFlashTiming);
  EXPECT_EQ(f.start_erase(9, 0), FlashStatus::bad_sector);
  EXPECT_EQ(f.start_program(2, std::vector<std::uint8_t>(4, 0), 0), FlashStatus::misaligned);
  EXPECT_FALSE(f.operation_pending());
  ASSERT_EQ(f.program(0, std::vector<std::uint8_t>(4, 0)), FlashStatus::ok);
  EXPECT_EQ(f.start_program(0, std::vector<std::uint8_t>(4, 0), 0), FlashStatus::not_erased);
}

// The supply fails while a started program runs: the poll that finds it due reports the
// torn write, as the blocking call would.
TEST(SimulatedNorFlash, APowerCutTearsAStartedProgram) {
  SimulatedNorFlash f(kGeometry);
  f.set_timing(kMcuFlashTiming);
  const std::vector<std::uint8_t> data = {1, 2, 3, 4, 5, 6, 7, 8};
  f.cut_power_after(1, PowerCut::torn);
  ASSERT_EQ(f.start_program(8, data, 0), FlashStatus::ok);
  EXPECT_EQ(f.poll_operation(10'000), FlashStatus::power_lost);
  f.power_on();
  EXPECT_EQ(read(f, 8, 8), (std::vector<std::uint8_t>{1, 2, 3, 4, 5, 6, 7, 0xFF}));
}

TEST(SimulatedNorFlash, InEccModeATornUnitReadsAsAHardwareFaultUntilErased) {
  SimulatedNorFlash f(kGeometry);
  f.set_ecc(true);
  const std::vector<std::uint8_t> data(16, 0x5A);
  f.cut_power_after(1, PowerCut::torn);
  EXPECT_EQ(f.program(0, data), FlashStatus::power_lost);
  f.power_on();
  const std::uint32_t unit = kGeometry.program_unit_bytes;
  std::vector<std::uint8_t> buf(unit);
  EXPECT_EQ(f.read(0, buf), FlashStatus::ok);                  // the units before the cut are whole
  EXPECT_EQ(f.read(16 - unit, buf), FlashStatus::hardware_fault);  // the one cut off mid-way
  std::vector<std::uint8_t> all(16);
  EXPECT_EQ(f.read(0, all), FlashStatus::hardware_fault);      // any read over it
  ASSERT_EQ(f.erase_sector(0), FlashStatus::ok);
  EXPECT_EQ(f.read(0, all), FlashStatus::ok);
  f.cut_power_after(1, PowerCut::torn);
  EXPECT_EQ(f.erase_sector(0), FlashStatus::power_lost);
  f.power_on();
  EXPECT_EQ(f.read(kGeometry.sector_size_bytes - unit, buf), FlashStatus::hardware_fault);  // a torn erase: the whole sector
}

// ---- Simulated NOR: power cuts ----
TEST(SimulatedNorFlash, CleanCutCompletesTheOperationThenNothingRuns) {
  SimulatedNorFlash f(kGeometry);
  const std::vector<std::uint8_t> data = {0x12, 0x34, 0x56, 0x78};
  f.cut_power_after(2, PowerCut::clean);
  std::vector<std::uint8_t> buf(4);
  EXPECT_EQ(f.read(0, buf), FlashStatus::ok);
  EXPECT_EQ(f.program(0, data), FlashStatus::ok);  // the last one with power
  EXPECT_FALSE(f.powered());
  EXPECT_EQ(f.program(4, data), FlashStatus::power_lost);
  EXPECT_EQ(f.erase_sector(0), FlashStatus::power_lost);
  EXPECT_EQ(f.read(0, buf), FlashStatus::power_lost);
  EXPECT_EQ(f.operation_count(), 2u);
  f.power_on();
  EXPECT_EQ(read(f, 0, 8), (std::vector<std::uint8_t>{0x12, 0x34, 0x56, 0x78, 0xFF, 0xFF, 0xFF, 0xFF}));
}

TEST(SimulatedNorFlash, TornProgramLeavesAllButTheLastByte) {
  SimulatedNorFlash f(kGeometry);
  const std::vector<std::uint8_t> data = {1, 2, 3, 4, 5, 6, 7, 8};
  f.cut_power_after(1, PowerCut::torn);
  EXPECT_EQ(f.program(8, data), FlashStatus::power_lost);
  f.power_on();
  EXPECT_EQ(read(f, 8, 8), (std::vector<std::uint8_t>{1, 2, 3, 4, 5, 6, 7, 0xFF}));
  // The programmed bytes count as programmed: the write cannot simply be repeated.
  EXPECT_EQ(f.program(8, data), FlashStatus::not_erased);
}

TEST(SimulatedNorFlash, TornEraseLeavesTheSecondHalfOfTheSector) {
  SimulatedNorFlash f(kGeometry);
  ASSERT_EQ(f.program(256, std::vector<std::uint8_t>(256, 0)), FlashStatus::ok);
  f.cut_power_after(1, PowerCut::torn);
  EXPECT_EQ(f.erase_sector(1), FlashStatus::power_lost);
  f.power_on();
  const std::vector<std::uint8_t> after = read(f, 256, 256);
  EXPECT_EQ(std::vector<std::uint8_t>(after.begin(), after.begin() + 128), std::vector<std::uint8_t>(128, 0xFF));
  EXPECT_EQ(std::vector<std::uint8_t>(after.begin() + 128, after.end()), std::vector<std::uint8_t>(128, 0x00));
  EXPECT_EQ(f.erase_count(1), 1u);
}

TEST(SimulatedNorFlash, TornReadDeliversNothing) {
  SimulatedNorFlash f(kGeometry);
  f.cut_power_after(1, PowerCut::torn);
  std::vector<std::uint8_t> buf(4, 0xAA);
  EXPECT_EQ(f.read(0, buf), FlashStatus::power_lost);
  EXPECT_EQ(buf, std::vector<std::uint8_t>(4, 0xAA));
}

TEST(SimulatedNorFlash, PowerOnCancelsAPendingCutAndTheLogCountsOperations) {
  SimulatedNorFlash f(kGeometry);
  f.cut_power_after(3, PowerCut::clean);
  f.power_on();
  for (int i = 0; i < 5; ++i) EXPECT_EQ(f.erase_sector(0), FlashStatus::ok);
  ASSERT_EQ(f.log().size(), 5u);
  EXPECT_EQ(f.log()[0].kind, FlashOperation::Kind::erase);
  EXPECT_EQ(f.erase_count(0), 5u);
}

TEST(SimulatedNorFlash, RefusesUnusableGeometry) {
  EXPECT_THROW(SimulatedNorFlash({.sector_size_bytes = 0, .sector_count = 4}), std::invalid_argument);
  EXPECT_THROW(SimulatedNorFlash({.sector_size_bytes = 100, .sector_count = 4, .program_unit_bytes = 8}),
               std::invalid_argument);
}

// ---- File-backed flash ----
TEST(FileFlash, KeepsItsContentsAcrossReopening) {
  const std::string path = temp_path("pvg-persist");
  std::filesystem::remove(path);
  std::string error;
  {
    auto f = FileFlash::open(path, kGeometry, error);
    ASSERT_TRUE(f) << error;
    ASSERT_EQ(f->program(512, std::vector<std::uint8_t>{9, 8, 7, 6}), FlashStatus::ok);
  }
  auto again = FileFlash::open(path, kGeometry, error);
  ASSERT_TRUE(again) << error;
  EXPECT_EQ(read(*again, 512, 4), (std::vector<std::uint8_t>{9, 8, 7, 6}));
  EXPECT_EQ(again->program(512, std::vector<std::uint8_t>(4, 0)), FlashStatus::not_erased);
  std::filesystem::remove(path);
}

TEST(FileFlash, NamesTheFileWhenItCannotBeUsed) {
  const std::string path = temp_path("pvg-size");
  {
    std::string error;
    ASSERT_TRUE(FileFlash::open(path, kGeometry, error)) << error;
  }
  std::string error;
  EXPECT_FALSE(FileFlash::open(path, {.sector_size_bytes = 512, .sector_count = 4, .program_unit_bytes = 4}, error));
  EXPECT_NE(error.find(path), std::string::npos) << error;
  EXPECT_NE(error.find("1024 bytes"), std::string::npos) << error;
  std::filesystem::remove(path);
  EXPECT_FALSE(FileFlash::open("/nonexistent-dir/x.flash", kGeometry, error));
  EXPECT_NE(error.find("/nonexistent-dir/x.flash"), std::string::npos) << error;
}

}  // namespace
}  // namespace pvg::target_host
