// The update session on its own (app/update_session.hpp), driven by the host's uploader
// over a pair of in-memory frame pipes, on the board's slots (ImageBoot) in a simulated NOR
// flash with MCU timing. A power cut after every flash operation of an upload, clean or
// torn: the running image always boots again, unchanged, and the inactive slot boots only
// when its commit record was whole. And the session's poll allocates nothing.
#include <gtest/gtest.h>

#include <array>
#include <memory>
#include <string>
#include <vector>

#include "allocation_counter.hpp"
#include "pvg/app/image_boot.hpp"
#include "pvg/app/update_session.hpp"
#include "pvg/can/ids.hpp"
#include "pvg/crypto/sha256.hpp"
#include "pvg/host/image_uploader.hpp"
#include "pvg/host/image_writer.hpp"
#include "pvg/target_host/simulated_nor_flash.hpp"
#include "data_dir.hpp"

namespace pvg::test {
namespace {

using target_host::PowerCut;

constexpr hal::FlashGeometry kGeometry{.sector_size_bytes = 4096, .sector_count = 8, .program_unit_bytes = 8};
constexpr std::uint32_t kCommitAddress = 8 * 4096 - image::kCommitRecordBytes;  // slot 1's commit record
constexpr hal::Micros kStepUs = 10;

std::vector<std::uint8_t> packed(std::uint32_t sequence) {
  host::GuideSet set;
  EXPECT_EQ(host::read_guide_set(pvg::test::data_path("guides/two_guides.json"), set), "");
  host::PackOptions o;
  o.sequence = sequence;
  o.created_unix_s = 1'700'000'000;
  o.board_check = false;
  std::vector<std::uint8_t> img;
  EXPECT_EQ(host::build_image(set, host::RobotSource{pvg::test::data_path("robots/panda_like.urdf")}, o, img), "");
  return img;
}

// One direction of frames, in a fixed ring (no heap).
struct Pipe {
  std::array<hal::CanFrame, 256> frames{};
  std::size_t head = 0, count = 0;
};

class PipePort final : public hal::Can {
 public:
  PipePort(Pipe& out, Pipe& in) : out_(&out), in_(&in) {}
  hal::SendResult send(const hal::CanFrame& f) noexcept override {
    if (out_->count == out_->frames.size()) return hal::SendResult::queue_full;
    out_->frames[(out_->head + out_->count++) % out_->frames.size()] = f;
    return hal::SendResult::ok;
  }
  bool receive(hal::CanFrame& f) noexcept override {
    if (in_->count == 0) return false;
    f = in_->frames[in_->head];
    in_->head = (in_->head + 1) % in_->frames.size();
    --in_->count;
    return true;
  }
  hal::ErrorState error_state() noexcept override { return hal::ErrorState::error_active; }

 private:
  Pipe* out_;
  Pipe* in_;
};

// The board's side (slots, the booted model, the session) and the host's uploader.
struct Rig {
  explicit Rig(target_host::SimulatedNorFlash& nor)
      : flash(&nor), boot(nor, image::split_in_halves(kGeometry)), port(to_host, to_app), bus_port(port, counters),
        host_port(to_app, to_host), session(nor, boot, {}), uploader(host_port, {}) {}

  bool boot_board() { return boot.load(engine).ok; }
  // One step: frames to the session, its poll, the uploader's poll.
  void step(bool count_session_allocations = false) {
    now += kStepUs;
    hal::CanFrame f;
    if (count_session_allocations) count_allocations(true);
    while (port.receive(f)) session.on_frame(f);
    session.poll(now, bus_port);
    if (count_session_allocations) count_allocations(false);
    uploader.poll(now);
  }
  bool run_upload(const std::vector<std::uint8_t>& image, bool count_session_allocations = false) {
    uploader.start(image);
    for (hal::Micros end = now + 5'000'000; now < end && !uploader.finished();) step(count_session_allocations);
    return uploader.ok();
  }

  target_host::SimulatedNorFlash* flash;
  app::ImageBoot<float> boot;
  GuideEngine<float> engine;
  Pipe to_app, to_host;
  PipePort port;
  app::Counters counters;
  app::BusPort bus_port;
  PipePort host_port;
  app::UpdateSession session;
  host::ImageUploader uploader;
  hal::Micros now = 0;
};

std::unique_ptr<target_host::SimulatedNorFlash> factory_board(const std::vector<std::uint8_t>& image) {
  auto flash = std::make_unique<target_host::SimulatedNorFlash>(kGeometry);
  image::ImageSlots<> factory(*flash, image::split_in_halves(kGeometry));
  auto scratch = std::make_unique<image::ImageModel<>>();
  (void)factory.boot(*scratch);
  EXPECT_TRUE(factory.install(image).ok());
  flash->set_timing(target_host::kMcuFlashTiming);
  return flash;
}

TEST(UpdateSession, ItsPollAllocatesNothing) {
  const std::vector<std::uint8_t> old_image = packed(10), new_image = packed(11);
  auto flash = factory_board(old_image);
  auto rig = std::make_unique<Rig>(*flash);
  ASSERT_TRUE(rig->boot_board());
  reset_allocations();
  ASSERT_TRUE(rig->run_upload(new_image, true)) << rig->uploader.error();
  EXPECT_EQ(allocations(), 0);
  EXPECT_EQ(rig->session.commits(), 1u);
}

// Requests the uploader never sends, as raw ISO-TP messages: each refused with its code.
struct RawHost {
  explicit RawHost(Rig& r) : rig(&r), link(config()) {}
  static can::IsoTpConfig config() {
    can::IsoTpConfig c;
    c.tx_id = can::id::kIsoTpHostToApp;
    c.rx_id = can::id::kIsoTpAppToHost;
    c.fd = true;
    c.tx_dl = 64;
    c.bit_rate_switch = true;
    return c;
  }
  // Sends `bytes` and steps until the app's reply.
  can::UpdateReply request(const std::vector<std::uint8_t>& bytes) {
    EXPECT_EQ(link.start_send(bytes), can::IsoTpStartError::ok);
    can::UpdateReply r{};
    for (int k = 0; k < 100'000; ++k) {
      rig->now += kStepUs;
      hal::CanFrame f;
      while (rig->port.receive(f)) rig->session.on_frame(f);
      rig->session.poll(rig->now, rig->bus_port);
      while (rig->host_port.receive(f)) link.on_frame(f);
      while (link.poll(rig->now, f)) (void)rig->host_port.send(f);
      if (link.rx_state() == can::IsoTpRxState::complete) {
        EXPECT_TRUE(can::decode_update_reply(link.message(), r));
        link.release_message();
        return r;
      }
    }
    ADD_FAILURE() << "no reply";
    return r;
  }
  Rig* rig;
  can::IsoTpEndpoint<64> link;
};

std::vector<std::uint8_t> begin_request(const std::vector<std::uint8_t>& image, std::uint32_t sequence) {
  can::UpdateBegin b;
  b.size = static_cast<std::uint32_t>(image.size());
  b.sequence = sequence;
  b.sha256 = crypto::sha256(image);
  std::vector<std::uint8_t> m(can::kUpdateBeginBytes);
  EXPECT_EQ(can::encode_update_begin(b, m), m.size());
  return m;
}

std::vector<std::uint8_t> data_request(const std::vector<std::uint8_t>& image, std::size_t offset, std::size_t n) {
  std::vector<std::uint8_t> m(can::kUpdateMaxRequestBytes);
  m.resize(can::encode_update_data(static_cast<std::uint32_t>(offset),
                                   std::span<const std::uint8_t>(image).subspan(offset, n), m));
  return m;
}

TEST(UpdateSession, RefusesEachBadRequestWithItsCode) {
  const std::vector<std::uint8_t> old_image = packed(10), new_image = packed(11);
  auto flash = factory_board(old_image);
  auto rig = std::make_unique<Rig>(*flash);
  ASSERT_TRUE(rig->boot_board());
  RawHost host(*rig);
  const auto code = [](const can::UpdateReply& r) { return static_cast<can::UpdateCode>(r.result); };
  EXPECT_EQ(code(host.request({3})), can::UpdateCode::no_session) << "commit without begin";
  EXPECT_EQ(code(host.request(data_request(new_image, 0, 64))), can::UpdateCode::no_session);
  EXPECT_EQ(code(host.request({9})), can::UpdateCode::bad_request) << "unknown kind";
  EXPECT_EQ(code(host.request({5, 0})), can::UpdateCode::bad_request) << "status with a byte too many";
  std::vector<std::uint8_t> short_begin = begin_request(new_image, 11);
  short_begin.pop_back();
  EXPECT_EQ(code(host.request(short_begin)), can::UpdateCode::bad_request);
  EXPECT_EQ(code(host.request(begin_request(std::vector<std::uint8_t>(20'000, 0), 11))), can::UpdateCode::bad_size);
  EXPECT_EQ(code(host.request(begin_request(new_image, 10))), can::UpdateCode::not_newer);
  EXPECT_EQ(rig->session.state(), can::UpdateState::idle);

  ASSERT_EQ(code(host.request(begin_request(new_image, 11))), can::UpdateCode::ok);
  const can::UpdateReply status = host.request({5});
  EXPECT_EQ(code(status), can::UpdateCode::ok);
  EXPECT_EQ(status.detail, static_cast<std::uint8_t>(can::UpdateState::receiving));
  EXPECT_EQ(code(host.request(data_request(new_image, 64, 64))), can::UpdateCode::out_of_order);
  EXPECT_EQ(code(host.request(data_request(new_image, 0, 100))), can::UpdateCode::misaligned);
  EXPECT_EQ(code(host.request({3})), can::UpdateCode::incomplete) << "the session stays open";
  const can::UpdateReply piece = host.request(data_request(new_image, 0, 1024));
  EXPECT_EQ(code(piece), can::UpdateCode::ok);
  EXPECT_EQ(piece.received, 1024u);
  std::vector<std::uint8_t> longer = new_image;
  longer.resize(new_image.size() + 64, 0);
  EXPECT_EQ(code(host.request(data_request(longer, 1024, longer.size() - 1024))), can::UpdateCode::overrun);
  EXPECT_EQ(rig->session.state(), can::UpdateState::idle) << "an overrun ends the session";
  // A begin whose sequence is not the image's: refused at commit, after the validator.
  ASSERT_EQ(code(host.request(begin_request(new_image, 12))), can::UpdateCode::ok);
  ASSERT_EQ(code(host.request(data_request(new_image, 0, 1024))), can::UpdateCode::ok);
  ASSERT_EQ(code(host.request(data_request(new_image, 1024, new_image.size() - 1024))), can::UpdateCode::ok);
  EXPECT_EQ(code(host.request({3})), can::UpdateCode::sequence_mismatch);
  image::ImageSlots<> slots(*flash, image::split_in_halves(kGeometry));
  EXPECT_NE(slots.inspect(1).state, image::SlotState::valid);
}

// The upload's flash operations, in a run without a cut: how many from the upload's
// start, and which one programs the commit record.
struct Plan {
  std::uint64_t operations = 0;
  std::uint64_t commit_op = 0;
};

Plan plan_upload(const std::vector<std::uint8_t>& old_image, const std::vector<std::uint8_t>& new_image) {
  auto flash = factory_board(old_image);
  auto rig = std::make_unique<Rig>(*flash);
  EXPECT_TRUE(rig->boot_board());
  const std::uint64_t start = flash->operation_count();
  EXPECT_TRUE(rig->run_upload(new_image)) << rig->uploader.error();
  Plan p;
  p.operations = flash->operation_count() - start;
  for (std::uint64_t k = start; k < flash->log().size(); ++k) {
    const target_host::FlashOperation& op = flash->log()[k];
    if (op.kind == target_host::FlashOperation::Kind::program && op.address == kCommitAddress) p.commit_op = k - start + 1;
  }
  return p;
}

TEST(UpdateSession, APowerCutAfterAnyFlashOperationKeepsTheRunningImage) {
  const std::vector<std::uint8_t> old_image = packed(10), new_image = packed(11);
  const Plan plan = plan_upload(old_image, new_image);
  ASSERT_GT(plan.commit_op, 0u);
  std::printf("[update power cut] %llu flash operations per upload of %zu bytes, the commit record at %llu\n",
              static_cast<unsigned long long>(plan.operations), new_image.size(),
              static_cast<unsigned long long>(plan.commit_op));
  for (const PowerCut kind : {PowerCut::clean, PowerCut::torn}) {
    for (std::uint64_t cut = 1; cut <= plan.operations; ++cut) {
      const std::string where = std::string(kind == PowerCut::clean ? "clean" : "torn") + " cut after operation " +
                                std::to_string(cut) + " of " + std::to_string(plan.operations);
      auto flash = factory_board(old_image);
      {
        auto rig = std::make_unique<Rig>(*flash);
        ASSERT_TRUE(rig->boot_board());
        flash->cut_power_after(cut, kind);
        (void)rig->run_upload(new_image);
        EXPECT_FALSE(flash->powered()) << where;
        // The guides in use never changed: the model loaded at boot is the old image's.
        EXPECT_EQ(rig->boot.running().header.sequence, 10u) << where;
        EXPECT_EQ(rig->engine.guide_count(), 2) << where;
      }
      flash->power_on();  // the board restarts
      flash->set_timing({});
      image::ImageSlots<> slots(*flash, image::split_in_halves(kGeometry));
      EXPECT_EQ(slots.inspect(0).state, image::SlotState::valid) << where;
      const bool committed = cut > plan.commit_op || (cut == plan.commit_op && kind == PowerCut::clean);
      const image::SlotReport inactive = slots.inspect(1);
      if (committed) {
        EXPECT_EQ(inactive.state, image::SlotState::valid) << where;
        EXPECT_EQ(inactive.trial, image::TrialState::pending) << where;
      } else {
        EXPECT_NE(inactive.state, image::SlotState::valid) << where << ": " << image::to_string(inactive.state);
      }
      auto model = std::make_unique<image::ImageModel<>>();
      const image::BootResult b = slots.boot(*model);
      ASSERT_TRUE(b.ok()) << where;
      EXPECT_EQ(model->header.sequence, committed ? 11u : 10u) << where;
    }
  }
}

}  // namespace
}  // namespace pvg::test
