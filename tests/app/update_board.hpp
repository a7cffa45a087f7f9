// Test support for the image update over the bus: a board (the app on its A/B slots in a
// simulated NOR flash, seven simulated drives, its update session) with an uploader port on
// the same simulated bus, the bundled guides packed into images, and lockstep stepping with
// the uploader. Shared by update_test.cpp and hot_swap_test.cpp.
#pragma once

#include <functional>
#include <memory>
#include <string>
#include <vector>

#include "app_rig.hpp"
#include "pvg/app/image_boot.hpp"
#include "pvg/app/update_session.hpp"
#include "pvg/host/image_uploader.hpp"
#include "pvg/host/image_writer.hpp"
#include "pvg/target_host/simulated_nor_flash.hpp"
#include "data_dir.hpp"

namespace pvg::test {

inline constexpr hal::FlashGeometry kGeometry{.sector_size_bytes = 4096, .sector_count = 8, .program_unit_bytes = 8};
inline constexpr std::uint32_t kConfirmCycles = 200;
inline constexpr std::uint32_t kIdleTimeoutUs = 200'000;  // short, to see the timeout cheaply

// The bundled two-guide set; with `copies` > 1 its guides repeated under new ids (a larger
// image, up to the default limit of 8 guides).
inline host::GuideSet two_guides(int copies = 1) {
  host::GuideSet set;
  EXPECT_EQ(host::read_guide_set(pvg::test::data_path("guides/two_guides.json"), set), "");
  const std::vector<host::Guide> two = set.guides;
  for (int c = 1; c < copies; ++c) {
    for (host::Guide g : two) {
      g.id += 10 * c;
      set.guides.push_back(g);
    }
  }
  return set;
}

// `set` packed with the bundled robot.
inline std::vector<std::uint8_t> packed_set(const host::GuideSet& set, std::uint32_t sequence, GuideMode mode,
                                            std::uint32_t tick_rate_hz = 1000) {
  host::PackOptions o;
  o.sequence = sequence;
  o.created_unix_s = 1'700'000'000;
  o.params.default_mode = mode;
  o.params.tick_rate_hz = tick_rate_hz;
  o.board_check = false;
  host::RobotSource robot{pvg::test::data_path("robots/panda_like.urdf")};
  std::vector<std::uint8_t> img;
  EXPECT_EQ(host::build_image(set, robot, o, img), "");
  return img;
}

inline std::vector<std::uint8_t> packed(std::uint32_t sequence, GuideMode mode, std::uint32_t tick_rate_hz = 1000,
                                        int copies = 1) {
  return packed_set(two_guides(copies), sequence, mode, tick_rate_hz);
}

struct BoardOptions {
  can::BusProfile profile = can::BusProfile::fd;
  can::CyclicProfile cyclic = can::CyclicProfile::standard;
  bool hot_swap = false;  // AppConfig::hot_swap
};

// The board with its update session attached, and an uploader port on the same bus.
struct Board {
  app::ImageBoot<float> boot;
  host::AppRig<float> rig;
  app::ControllerApp<float>& app = rig.app();
  app::UpdateSession session;
  target_host::SimCanPort& uploader_port;

  Board(hal::Flash& flash, const BoardOptions& o = {})
      : boot(flash, image::split_in_halves(kGeometry)),
        rig(test_inputs().robot, ready_pose(), boot, config(o), options(o)),
        session(flash, boot, update_config(o)),
        uploader_port(rig.bus().attach("uploader")) {
    app.attach_update(session);
  }
  static can::BitRates rates(const BoardOptions& o) {
    return o.profile == can::BusProfile::fd ? can::BitRates{1'000'000, 5'000'000} : can::BitRates{1'000'000, 1'000'000};
  }
  static app::ControllerApp<float>::Config config(const BoardOptions& o) {
    auto c = host::app_config<float>(test_inputs().robot, o.profile, rates(o), o.cyclic);
    c.trial_confirm_cycles = kConfirmCycles;
    c.hot_swap = o.hot_swap;
    if (o.profile == can::BusProfile::classic) c.hold_cycles = 1;  // at 250 Hz 3 cycles outlast the 10 ms ramp
    return c;
  }
  static host::AppRig<float>::Options options(const BoardOptions& o) {
    host::AppRig<float>::Options r;
    r.profile = o.profile;
    r.rates = rates(o);
    r.drives.plant_step_s = 1e-4;
    r.drives.rated_torque_mnm = host::rated_torques_mnm(test_inputs().robot);
    return r;
  }
  static app::UpdateConfig update_config(const BoardOptions& o) {
    app::UpdateConfig c;
    c.profile = o.profile;
    c.idle_timeout_us = kIdleTimeoutUs;
    return c;
  }
  std::uint32_t sequence() const { return boot.running().header.sequence; }
  image::SlotReport inactive() { return boot.slots().inspect(1); }
};

// A factory-fresh board with `image` committed permanent in slot 0.
inline void factory_install(hal::Flash& flash, const std::vector<std::uint8_t>& image) {
  image::ImageSlots<> factory(flash, image::split_in_halves(kGeometry));
  auto scratch = std::make_unique<image::ImageModel<>>();
  (void)factory.boot(*scratch);
  ASSERT_TRUE(factory.install(image).ok());
}

// Steps the rig, polling the uploader before the app each step, until `done` or the timeout.
inline bool upload_until(Board& b, host::ImageUploader& up, const std::function<bool()>& done, std::uint64_t timeout_us,
                  const bool* paused = nullptr) {
  b.rig.before_drives([&] {
    if (paused == nullptr || !*paused) up.poll(b.rig.now_us());
  });
  const bool ok = b.rig.run_until(done, timeout_us);
  b.rig.before_drives({});
  return ok;
}

}  // namespace pvg::test
