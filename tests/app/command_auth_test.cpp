// Authenticated host commands (app/command_auth.hpp, issue 19 item 4) on the app rig: with
// a MAC key attached, an unauthenticated, replayed, stale or wrongly-MACed enable,
// disable or set_mode is refused with its own counter and never acted on; an authentic,
// fresh one is acted on; reads stay plain; and the same for the image upload's requests
// (update_board.hpp). Both bus profiles for the command frame.
#include <gtest/gtest.h>

#include <memory>
#include <vector>

#include "app_rig.hpp"
#include "pvg/app/command_auth.hpp"
#include "pvg/can/emcy.hpp"
#include "pvg/can/secured_messages.hpp"
#include "pvg/security/monotonic_counter.hpp"
#include "pvg/target_host/simulated_nor_flash.hpp"
#include "update_board.hpp"

namespace pvg::test {
namespace {

using app::AppState;
using app::Counter;
using can::HostCommandKind;
using can::SecuredLink;

constexpr keys::MacKey kKey = {0x10, 0x32, 0x54, 0x76, 0x98, 0xba, 0xdc, 0xfe, 0x01, 0x23, 0x45, 0x67, 0x89, 0xab, 0xcd, 0xef,
                               0x11, 0x22, 0x33, 0x44, 0x55, 0x66, 0x77, 0x88, 0x99, 0xaa, 0xbb, 0xcc, 0xdd, 0xee, 0xff, 0x00};
constexpr std::uint16_t kEpoch = 7;

// What a host that holds `key` sends: the command under freshness value `fv`.
hal::CanFrame secured(can::BusProfile p, HostCommandKind kind, std::uint8_t arg, std::uint32_t fv,
                      const keys::MacKey& key = kKey) {
  can::SecuredHostCommandBody body{kind, arg, {}};
  const std::array<std::uint8_t, 2> authentic{static_cast<std::uint8_t>(kind), arg};
  body.mac = app::secoc_mac(key, can::id::kHostCommand, authentic, fv);
  return can::encode_secured_host_command(p, static_cast<std::uint8_t>(fv), body);
}

struct AuthRig {
  explicit AuthRig(can::BusProfile p = can::BusProfile::fd)
      : rig(options(p), [p](auto& c) {
          if (p == can::BusProfile::classic) c.hold_cycles = 1;  // 4 ms cycles (app_test.cpp's classic rig)
        }) {}
  static RigOptions options(can::BusProfile p) {
    RigOptions o;
    o.profile = p;
    if (p == can::BusProfile::classic) {
      o.rates = {1'000'000, 1'000'000};
      o.tick_rate_hz = 250;  // 7 drives at 1 kHz are over the classic bus's budget
    }
    return o;
  }
  AppRig<float> rig;
  app::CommandAuth auth{kKey, kEpoch};
  std::uint32_t c(Counter k) { return rig.app().counter(k); }
  void send(const hal::CanFrame& f) { ASSERT_EQ(rig.host_port().send(f), hal::SendResult::ok); }
  // The acks the host saw, for command kind `kind`.
  int acks(HostCommandKind kind) {
    int n = 0;
    for (const hal::CanFrame& f : rig.host_rx()) {
      can::HostCommand cmd;
      can::HostResult r{};
      if (can::decode_host_ack(f, rig.app().config().profile, cmd, r) == can::HostDecode::ok && cmd.kind == kind) ++n;
    }
    return n;
  }
};

// A latched drive fault, as issue 19 found it: any node's enable cleared it.
void latch_fault(AuthRig& r) {
  ASSERT_TRUE(r.rig.run_to_running());
  r.rig.drives().drive(2).inject_fault(can::emcy_code::kOverCurrent);
  r.rig.run_cycles(5);
  ASSERT_EQ(r.rig.app().state(), AppState::fault);
  r.rig.run_cycles(5);
}

TEST(CommandAuth, AnUnauthenticatedEnableDoesNothing) {
  AuthRig r;
  r.rig.app().attach_command_auth(r.auth);
  ASSERT_NO_FATAL_FAILURE(latch_fault(r));
  r.rig.send_host(HostCommandKind::enable, 0);  // the plain frame any node can send
  r.rig.run_cycles(50);
  EXPECT_EQ(r.rig.app().state(), AppState::fault);
  EXPECT_EQ(r.rig.app().fault_cause(), app::FaultCause::emergency);
  EXPECT_EQ(r.c(Counter::command_unauthenticated), 1u);
  EXPECT_EQ(r.rig.app().counter(Counter::host_command_rejected), 1u);
  EXPECT_EQ(r.acks(HostCommandKind::enable), 0) << "refused without an answer, as a corrupt command";
  // The same enable, authenticated and fresh, recovers.
  r.send(secured(can::BusProfile::fd, HostCommandKind::enable, 0, (kEpoch << 16) + 1));
  ASSERT_TRUE(r.rig.run_to_running(100'000));
  EXPECT_EQ(r.acks(HostCommandKind::enable), 1);
  EXPECT_EQ(r.auth.last_accepted(SecuredLink::host_command), (std::uint32_t{kEpoch} << 16) + 1);
}

TEST(CommandAuth, ReplayedStaleAndWronglyMacedCommandsAreRefusedEachWithItsCounter) {
  for (const can::BusProfile p : {can::BusProfile::fd, can::BusProfile::classic}) {
    SCOPED_TRACE(p == can::BusProfile::fd ? "fd" : "classic");
    AuthRig r(p);
    r.rig.app().attach_command_auth(r.auth);
    ASSERT_TRUE(r.rig.run_to_running());
    const std::uint32_t base = std::uint32_t{kEpoch} << 16;
    // soft at base + 5 (values may be skipped), then hard at base + 6: both acted on.
    r.send(secured(p, HostCommandKind::set_mode, 1, base + 5));
    r.rig.run_cycles(3);
    EXPECT_EQ(r.rig.app().mode(), GuideMode::soft);
    const hal::CanFrame hard = secured(p, HostCommandKind::set_mode, 2, base + 6);
    r.send(hard);
    r.rig.run_cycles(3);
    ASSERT_EQ(r.rig.app().mode(), GuideMode::hard);
    // Replayed: the frame of base + 6 again, after the app went back to soft.
    r.send(secured(p, HostCommandKind::set_mode, 1, base + 7));
    r.rig.run_cycles(3);
    ASSERT_EQ(r.rig.app().mode(), GuideMode::soft);
    r.send(secured(p, HostCommandKind::set_mode, 2, base + 6));  // a copy of `hard`'s MAC and freshness
    r.rig.run_cycles(3);
    EXPECT_EQ(r.rig.app().mode(), GuideMode::soft);
    EXPECT_EQ(r.c(Counter::command_stale), 1u) << "base + 6 is below the last (base + 7)";
    r.send(secured(p, HostCommandKind::set_mode, 1, base + 7));  // the last accepted, again
    r.rig.run_cycles(3);
    EXPECT_EQ(r.c(Counter::command_replayed), 1u);
    // A correct MAC for a value of the previous boot (epoch 6): its low byte rebuilds to a
    // value of this epoch, under which the MAC is wrong.
    r.send(secured(p, HostCommandKind::set_mode, 2, ((kEpoch - 1u) << 16) + 100));
    r.rig.run_cycles(3);
    EXPECT_EQ(r.rig.app().mode(), GuideMode::soft);
    // Wrong MAC: another key; and the right key with one bit of the MAC flipped.
    keys::MacKey other = kKey;
    other[0] ^= 1;
    r.send(secured(p, HostCommandKind::set_mode, 2, base + 8, other));
    hal::CanFrame flipped = secured(p, HostCommandKind::disable, 0, base + 8);
    flipped.data[7] ^= 0x40;
    flipped.data[0] = can::e2e_crc(flipped);  // a bus-level intact frame: only the MAC is wrong
    r.send(flipped);
    r.rig.run_cycles(3);
    EXPECT_EQ(r.c(Counter::command_bad_mac), 3u) << "the other key, the flipped bit, and the other boot's value"
                                                    " (its low byte rebuilds to a value of this epoch)";
    EXPECT_EQ(r.rig.app().mode(), GuideMode::soft);
    EXPECT_EQ(r.rig.app().state(), AppState::running);
    EXPECT_EQ(r.c(Counter::command_unauthenticated), 0u);
    EXPECT_EQ(r.acks(HostCommandKind::set_mode), 3) << "only the three accepted commands are answered";
    // After all that, the next authentic value is acted on.
    r.send(secured(p, HostCommandKind::disable, 0, base + 8));
    r.rig.run_cycles(3);
    EXPECT_EQ(r.rig.app().state(), AppState::disabled);
  }
}

TEST(CommandAuth, AStaleFrameWithinTheWindowIsToldFromAWrongMac) {
  app::Counters counters;
  app::CommandAuth auth(kKey, kEpoch);
  auth.count_into(counters);
  const std::uint32_t base = std::uint32_t{kEpoch} << 16;
  const auto body = [](std::uint32_t fv) {
    can::SecuredHostCommandBody b{HostCommandKind::enable, 0, {}};
    const std::array<std::uint8_t, 2> authentic{static_cast<std::uint8_t>(b.kind), b.argument};
    b.mac = app::secoc_mac(kKey, can::id::kHostCommand, authentic, fv);
    return b;
  };
  EXPECT_EQ(auth.check_host_command(0x10, body(base + 0x10)), can::SecOcVerdict::ok);
  EXPECT_EQ(auth.check_host_command(0x20, body(base + 0x20)), can::SecOcVerdict::ok);
  EXPECT_EQ(auth.check_host_command(0x10, body(base + 0x10)), can::SecOcVerdict::stale);
  EXPECT_EQ(auth.check_host_command(0x20, body(base + 0x20)), can::SecOcVerdict::replayed);
  // The low byte wraps: 0x05 after 0x20 stands for base + 0x105.
  EXPECT_EQ(auth.check_host_command(0x05, body(base + 0x105)), can::SecOcVerdict::ok);
  EXPECT_EQ(auth.last_accepted(SecuredLink::host_command), base + 0x105);
  // The last value of the epoch is accepted once; the next one would be the next boot's.
  EXPECT_EQ(auth.check_host_command(0xFF, body(base + 0xFFFF)), can::SecOcVerdict::bad_mac)
      << "0xFF rebuilds to base + 0x1FF, not to the end of the epoch";
  EXPECT_EQ(counters[Counter::command_stale], 1u);
  EXPECT_EQ(counters[Counter::command_replayed], 1u);
  EXPECT_EQ(counters[Counter::command_bad_mac], 1u);
}

TEST(CommandAuth, ReadsStayPlainAndTheFreshnessIsReadable) {
  AuthRig r;
  r.rig.app().attach_command_auth(r.auth);
  ASSERT_TRUE(r.rig.run_to_running());
  r.rig.send_host(HostCommandKind::read_counter, 0);
  r.rig.send_host(HostCommandKind::read_freshness, static_cast<std::uint8_t>(SecuredLink::host_command));
  r.rig.run_cycles(3);
  EXPECT_EQ(r.acks(HostCommandKind::read_counter), 1);
  EXPECT_EQ(r.acks(HostCommandKind::read_freshness), 1);
  int answers = 0;
  for (const hal::CanFrame& f : r.rig.host_rx()) {
    can::HostFreshness v;
    if (can::decode_host_freshness(f, can::BusProfile::fd, v) == can::HostDecode::ok) {
      EXPECT_EQ(v.link, SecuredLink::host_command);
      EXPECT_EQ(v.last_accepted, std::uint32_t{kEpoch} << 16) << "nothing accepted yet this boot";
      ++answers;
    }
  }
  EXPECT_EQ(answers, 1);
  EXPECT_EQ(r.c(Counter::command_unauthenticated), 0u);
}

TEST(CommandAuth, WithoutAKeyEverythingIsAsBefore) {
  AuthRig r;  // no attach_command_auth
  ASSERT_NO_FATAL_FAILURE(latch_fault(r));
  r.send(secured(can::BusProfile::fd, HostCommandKind::set_mode, 1, 1));  // an 8-byte command: not the format
  r.rig.send_host(HostCommandKind::read_freshness, 0);
  r.rig.send_host(HostCommandKind::enable, 0);
  ASSERT_TRUE(r.rig.run_to_running(100'000));
  EXPECT_EQ(r.rig.app().counter(Counter::host_command_rejected), 2u) << "the wrong format, the unknown command";
  EXPECT_EQ(r.rig.app().mode(), GuideMode::hard);
  EXPECT_EQ(r.c(Counter::command_unauthenticated), 0u);
}

// An update request as the host sends it (kind | secured bit, then freshness and MAC).
std::vector<std::uint8_t> secured_request(can::UpdateKind kind, std::uint32_t fv) {
  std::vector<std::uint8_t> m{static_cast<std::uint8_t>(static_cast<std::uint8_t>(kind) | can::kSecuredKind)};
  can::SecuredTrailer t{fv, app::secoc_mac(kKey, can::id::kIsoTpHostToApp, m, fv)};
  m.resize(1 + can::kSecuredTrailerBytes);
  EXPECT_TRUE(wire::encode(t, std::span<std::uint8_t>(m).subspan(1)));
  return m;
}

// The resynchronisation rule across a reboot: each boot raises the boot counter in flash
// and takes the new value as its epoch, so what was recorded before is refused after.
TEST(CommandAuth, EveryBootHasANewEpochAndTheLastBootsFramesAreRefused) {
  const hal::FlashGeometry g{.sector_size_bytes = 256, .sector_count = 2, .program_unit_bytes = 8};
  target_host::SimulatedNorFlash flash(g);
  std::vector<hal::CanFrame> recorded_commands;
  std::vector<std::vector<std::uint8_t>> recorded_requests;
  std::uint32_t boot1_last = 0;
  {
    security::MonotonicCounter boots(flash, 0, 1);
    std::uint16_t epoch = 0;
    ASSERT_EQ(app::next_boot_epoch(boots, epoch), app::EpochStatus::ok);
    EXPECT_EQ(epoch, 1u) << "a blank counter: the first boot is epoch 1";
    app::CommandAuth auth(kKey, epoch);
    const std::uint32_t base = std::uint32_t{epoch} << 16;
    const hal::CanFrame f = secured(can::BusProfile::fd, HostCommandKind::enable, 0, base + 1);
    std::uint8_t low = 0;
    can::SecuredHostCommandBody body;
    ASSERT_EQ(can::decode_secured_host_command(f, can::BusProfile::fd, low, body), can::HostDecode::ok);
    EXPECT_EQ(auth.check_host_command(low, body), can::SecOcVerdict::ok);
    recorded_commands.push_back(f);
    const std::vector<std::uint8_t> abort = secured_request(can::UpdateKind::abort, base + 1);
    std::span<const std::uint8_t> request;
    EXPECT_EQ(auth.check_update_request(abort, request), can::SecOcVerdict::ok);
    EXPECT_EQ(request.size(), 1u);
    recorded_requests.push_back(abort);
    boot1_last = auth.last_accepted(SecuredLink::update);
  }
  // The reboot.
  security::MonotonicCounter boots(flash, 0, 1);
  std::uint16_t epoch = 0;
  ASSERT_EQ(app::next_boot_epoch(boots, epoch), app::EpochStatus::ok);
  EXPECT_EQ(epoch, 2u);
  app::Counters counters;
  app::CommandAuth auth(kKey, epoch);
  auth.count_into(counters);
  EXPECT_GT(auth.last_accepted(SecuredLink::update), boot1_last) << "the floor is above every value of boot 1";
  std::uint8_t low = 0;
  can::SecuredHostCommandBody body;
  ASSERT_EQ(can::decode_secured_host_command(recorded_commands[0], can::BusProfile::fd, low, body), can::HostDecode::ok);
  EXPECT_NE(auth.check_host_command(low, body), can::SecOcVerdict::ok);
  std::span<const std::uint8_t> request;
  EXPECT_EQ(auth.check_update_request(recorded_requests[0], request), can::SecOcVerdict::stale)
      << "the full freshness value names the old epoch";
  EXPECT_EQ(counters[Counter::command_stale], 1u);
  EXPECT_EQ(counters[Counter::command_bad_mac], 1u) << "the host command's low byte rebuilds to a value of epoch 2";
  // The host resynchronises: last accepted + 1.
  EXPECT_EQ(auth.check_update_request(secured_request(can::UpdateKind::abort, auth.last_accepted(SecuredLink::update) + 1),
                                      request),
            can::SecOcVerdict::ok);
}

TEST(CommandAuth, WithoutAProvablyNewEpochNothingIsFresh) {
  // The counter at its last epoch: exhausted.
  const hal::FlashGeometry g{.sector_size_bytes = 256, .sector_count = 2, .program_unit_bytes = 8};
  target_host::SimulatedNorFlash flash(g);
  security::MonotonicCounter boots(flash, 0, 1);
  ASSERT_EQ(boots.mount(), security::CounterStatus::ok);
  ASSERT_EQ(boots.raise_to(0xFFFF), security::CounterStatus::ok);
  std::uint16_t epoch = 0;
  EXPECT_EQ(app::next_boot_epoch(boots, epoch), app::EpochStatus::exhausted);
  security::MonotonicCounter same_sectors(flash, 0, 0);
  EXPECT_EQ(app::next_boot_epoch(same_sectors, epoch), app::EpochStatus::counter_error);
  // Fail closed: an authentic, otherwise fresh request is refused.
  app::CommandAuth auth(kKey, 0xFFFF);
  auth.refuse_all();
  std::span<const std::uint8_t> request;
  EXPECT_EQ(auth.check_update_request(secured_request(can::UpdateKind::abort, 0xFFFF0001u), request),
            can::SecOcVerdict::stale);
}

// The upload's requests, on the update board (A/B slots, update session).
struct AuthUpload : ::testing::Test {
  std::unique_ptr<target_host::SimulatedNorFlash> flash = std::make_unique<target_host::SimulatedNorFlash>(kGeometry);
  std::vector<std::uint8_t> old_image = packed(10, GuideMode::hard);
  std::vector<std::uint8_t> new_image = packed(11, GuideMode::soft);
  void SetUp() override { ASSERT_NO_FATAL_FAILURE(factory_install(*flash, old_image)); }
};

TEST_F(AuthUpload, AnAuthenticatedUploadCommitsAndAPlainOneIsRefusedUntouched) {
  Board b(*flash);
  app::CommandAuth auth(kKey, kEpoch);
  b.app.attach_command_auth(auth);
  const auto counter = [&](Counter k) { return b.app.counter(k); };
  ASSERT_TRUE(b.rig.run_to_running());
  {
    host::ImageUploader plain(b.uploader_port, {});
    plain.start(new_image);
    ASSERT_TRUE(upload_until(b, plain, [&] { return plain.finished(); }, 1'000'000));
    EXPECT_FALSE(plain.ok());
    ASSERT_TRUE(plain.last_reply().has_value());
    EXPECT_EQ(plain.last_reply()->result, static_cast<std::uint8_t>(can::UpdateCode::not_authentic)) << plain.error();
    EXPECT_EQ(plain.last_reply()->detail, static_cast<std::uint8_t>(can::SecOcVerdict::unauthenticated));
    EXPECT_FALSE(b.session.open()) << "begin was not acted on: nothing erased";
    EXPECT_EQ(counter(Counter::command_unauthenticated), 1u);
  }
  {
    host::UploadOptions o;
    o.mac_key = kKey;
    o.mac_key->back() ^= 0x80;  // the wrong key
    host::ImageUploader wrong(b.uploader_port, o);
    wrong.start(new_image);
    ASSERT_TRUE(upload_until(b, wrong, [&] { return wrong.finished(); }, 1'000'000));
    EXPECT_FALSE(wrong.ok());
    EXPECT_EQ(wrong.last_reply()->detail, static_cast<std::uint8_t>(can::SecOcVerdict::bad_mac)) << wrong.error();
    EXPECT_FALSE(b.session.open());
    EXPECT_EQ(counter(Counter::command_bad_mac), 1u);
  }
  host::UploadOptions o;
  o.mac_key = kKey;
  host::ImageUploader up(b.uploader_port, o);
  up.start(new_image);
  ASSERT_TRUE(upload_until(b, up, [&] { return up.finished(); }, 5'000'000));
  ASSERT_TRUE(up.ok()) << up.error();
  EXPECT_EQ(b.session.commits(), 1u);
  EXPECT_EQ(b.inactive().sequence, 11u);
  const std::uint32_t requests = 2 + static_cast<std::uint32_t>((new_image.size() + 959) / 960);  // begin, data…, commit
  EXPECT_EQ(auth.last_accepted(SecuredLink::update), (std::uint32_t{kEpoch} << 16) + requests);
  EXPECT_EQ(b.app.counter(Counter::feedback_missing), 0u);
  // A replay of the whole upload's last request (commit) changes nothing: refused as replayed.
  const std::vector<std::uint8_t> commit = secured_request(can::UpdateKind::commit, auth.last_accepted(SecuredLink::update));
  std::span<const std::uint8_t> request;
  EXPECT_EQ(auth.check_update_request(commit, request), can::SecOcVerdict::replayed);
  EXPECT_EQ(counter(Counter::command_replayed), 1u);
}

}  // namespace
}  // namespace pvg::test
