#include "app_trace.hpp"

#include <CLI/CLI.hpp>
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <iostream>
#include <iterator>
#include <memory>
#include <optional>
#include <stdexcept>
#include <sstream>
#include <string>
#include <vector>

#include "pvg/app/controller_app.hpp"
#include "pvg/app/image_boot.hpp"
#include "pvg/app/update_session.hpp"
#include "pvg/fixed/engine.hpp"
#include "pvg/host/atomic_write.hpp"
#include "pvg/host/app_rig.hpp"
#include "pvg/host/guide_set.hpp"
#include "pvg/host/image_inspect.hpp"
#include "pvg/host/image_uploader.hpp"
#include "pvg/host/image_writer.hpp"
#include "pvg/host/scripted_hand.hpp"
#include "pvg/host/torque_limits.hpp"
#include "pvg/host/urdf_chain.hpp"
#include "pvg/target_host/file_flash.hpp"

namespace pvg::fwdata {

namespace {

struct TraceStep {
  hal::Micros t_us = 0;
  std::vector<hal::CanFrame> rx, tx;
  std::uint8_t state = 0;
};

struct Options {
  std::string image, flash_out, urdf, output, scalar = "float";
  std::uint32_t sector_bytes = 8192, sectors = 16, program_unit = 4;
  std::uint32_t cycles = 300;          // running cycles recorded
  std::uint32_t mode_change_at = 150;  // running cycle at which the host asks for soft mode
  double push_n = 15.0;                // amplitude of the scripted hand push at the tool [N]
  double push_hz = 2.0;                // its frequency [Hz]
  // The upload scenario (--upload-guides): the set the image was packed from, plus one new
  // guide, packed as the next sequence and uploaded over the bus while the app runs.
  std::string upload_guides;
  std::uint32_t upload_at = 20;         // running cycle at which the uploader starts
  std::uint32_t confirm_cycles = 100;   // AppConfig::trial_confirm_cycles of the hot-swapped image
  std::uint32_t after_confirm = 20;     // running cycles recorded after the confirm
};

// The uploaded set: `base` and a new guide, guide 1's Gaussians 4 cm higher under the next
// free id. It stands for a guide taught on the robot (training is tested elsewhere): what
// this scenario exercises is the transport, the commit and the swap of a new guide's cart.
host::GuideSet with_new_guide(host::GuideSet base) {
  host::Guide g = base.guides.front();
  int id = 0;
  for (const host::Guide& h : base.guides) id = std::max(id, h.id);
  g.id = id + 1;
  g.name += " +4 cm";
  for (host::Gaussian4& c : g.gmm.components) c.mean(3) += 0.04;  // z [m]
  base.guides.push_back(g);
  return base;
}

// The next image: `guides` plus a new guide, packed with the running image's parameters,
// robot and creation time, as sequence + 1 (the hot swap needs the chain and params
// sections byte-identical).
std::vector<std::uint8_t> next_image(const Options& o, const std::vector<std::uint8_t>& current) {
  host::GuideSet set;
  if (std::string e = host::read_guide_set(o.upload_guides, set); !e.empty()) throw std::runtime_error(e);
  const host::ImageReport cur = host::inspect_image(current);
  if (!cur.verdict.ok()) throw std::runtime_error(o.image + ": not a valid image");
  host::PackOptions pack;
  pack.params = convert_params<double>(image::params_from_record(cur.params));
  pack.created_unix_s = cur.header.created_unix_s;
  pack.sequence = cur.header.sequence;
  pack.fixed_form = (cur.header.flags & image::kFlagFixedForm) != 0;  // as the running image
  std::vector<std::uint8_t> again, next;
  const host::RobotSource robot{o.urdf};
  if (std::string e = host::build_image(set, robot, pack, again); !e.empty()) throw std::runtime_error(e);
  if (again != current) {
    throw std::runtime_error(o.image + " was not packed from " + o.upload_guides + " and " + o.urdf +
                             " with its own parameters: the new image's sections would differ");
  }
  pack.sequence = cur.header.sequence + 1;
  if (std::string e = host::build_image(with_new_guide(set), robot, pack, next); !e.empty()) {
    throw std::runtime_error(e);
  }
  return next;
}

std::string frames_text(const std::vector<TraceStep>& steps, bool rx, std::string& bytes, std::size_t& at) {
  std::ostringstream o;
  for (const TraceStep& s : steps) {
    for (const hal::CanFrame& f : rx ? s.rx : s.tx) {
      const unsigned flags = (f.extended ? 1u : 0u) | (f.fd ? 2u : 0u) | (f.bit_rate_switch ? 4u : 0u);
      o << "  {0x" << std::hex << f.id << std::dec << ", " << flags << ", " << unsigned(f.length) << ", " << at << "},\n";
      for (int i = 0; i < f.length; ++i) {
        bytes += std::to_string(unsigned(f.data[static_cast<std::size_t>(i)]));
        bytes += (at + 1) % 24 == 0 ? ",\n" : ",";
        ++at;
      }
    }
  }
  return o.str();
}

template <typename S>
int run(const Options& o, const host::UrdfChain& robot, const std::vector<std::uint8_t>& image_bytes,
        const std::vector<std::uint8_t>& upload) {
  const hal::FlashGeometry geometry{o.sector_bytes, o.sectors, o.program_unit, 0xFF};
  std::remove(o.flash_out.c_str());
  std::string error;
  auto flash = target_host::FileFlash::open(o.flash_out, geometry, error);
  if (!flash) {
    std::cerr << "pvg-fwdata app: " << error << "\n";
    return 1;
  }
  const image::SlotLayout layout = image::split_in_halves(geometry);
  {
    image::ImageSlots<> slots(*flash, layout);
    image::ImageModel<> scratch;
    (void)slots.boot(scratch);  // both slots empty: nothing runs, slot 0 is the target
    const image::UpdateResult r = slots.install(image_bytes);
    if (!r.ok()) {
      std::cerr << "pvg-fwdata app: " << o.image << ": install into slot 0 failed: " << image::to_string(r.status)
                << "\n";
      return 1;
    }
  }
  // The host app runs on a copy: the region file is the board's flash before the run, and
  // an upload writes the other slot.
  const std::string run_flash_path = o.flash_out + ".host-run";
  std::unique_ptr<target_host::FileFlash> run_flash;
  {
    flash.reset();
    std::ifstream from(o.flash_out, std::ios::binary);
    std::ofstream to(run_flash_path, std::ios::binary | std::ios::trunc);
    to << from.rdbuf();
    if (!to.good()) {
      std::cerr << "pvg-fwdata app: " << run_flash_path << ": cannot write\n";
      return 1;
    }
  }
  run_flash = target_host::FileFlash::open(run_flash_path, geometry, error);
  if (!run_flash) {
    std::cerr << "pvg-fwdata app: " << error << "\n";
    return 1;
  }

  app::ImageBoot<S> boot(*run_flash, layout);
  typename host::AppRig<S>::Options options;
  options.drives.plant_step_s = 2.5e-4;
  options.drives.rated_torque_mnm = host::rated_torques_mnm(robot);
  auto config = host::app_config<S>(robot, options.profile, options.rates);
  const bool uploading = !upload.empty();
  if (uploading) {
    config.hot_swap = true;
    config.trial_confirm_cycles = o.confirm_cycles;
  }
  host::AppRig<S> rig(robot, host::panda_ready_pose(), boot, config, options);
  auto& app = rig.app();
  app::UpdateConfig update_config;
  update_config.profile = options.profile;
  app::UpdateSession session(*run_flash, boot, update_config);
  if (uploading) app.attach_update(session);
  host::UploadOptions upload_options;
  upload_options.profile = options.profile;
  std::optional<host::ImageUploader> uploader;  // on the bus only in the upload scenario
  if (uploading) uploader.emplace(rig.bus().attach("uploader"), upload_options);
  rig.app_tap().record(true);

  std::vector<TraceStep> steps;
  std::uint8_t last_state = 0xFF;
  std::uint32_t running_from = 0;
  std::uint64_t running_ns = 0;
  bool sent_mode = false, upload_started = false;
  std::uint32_t swapped_at = 0, confirmed_at = 0;  // running cycles; 0: not yet
  std::size_t swap_step = 0;
  rig.before_drives([&] {
    if (upload_started) uploader->poll(rig.now_us());
    if (running_from == 0) return;
    // The user's hand: a scripted push at the tool that moves the arm through the
    // guides' field, so the torques carry the guide forces, not only gravity.
    const double t = static_cast<double>(rig.now_ns() - running_ns) * 1e-9;
    const double w = 2 * 3.141592653589793 * o.push_hz;
    rig.drives().plant().set_tool_force(o.push_n * Vec3<double>(std::sin(w * t), std::cos(w * t) - 1, 0.5 * std::sin(2 * w * t)));
  });
  const std::uint64_t limit_ns = 20'000'000'000ull;
  while (rig.now_ns() < limit_ns) {
    rig.step();
    const auto state = static_cast<std::uint8_t>(app.state());
    const host::AppPort& tap = rig.app_tap();
    // While an update runs the session and the swap also work in polls that move no frame
    // (flash operations, the swap between two ticks): the board replays every poll then.
    if (!tap.received.empty() || !tap.sent.empty() || state != last_state || (upload_started && confirmed_at == 0)) {
      steps.push_back({rig.now_us(), tap.received, tap.sent, state});
      last_state = state;
    }
    if (app.state() == app::AppState::fault) {
      std::cerr << "pvg-fwdata app: the host app latched a fault: " << app::to_string(app.fault_cause()) << "\n";
      return 1;
    }
    if (app.state() == app::AppState::running && running_from == 0) {
      running_from = app.last_cycle().index;
      running_ns = rig.now_ns();
    }
    if (running_from == 0) continue;
    const std::uint32_t ran = app.last_cycle().index - running_from;
    if (!sent_mode && ran >= o.mode_change_at) {
      if (rig.send_host(can::HostCommandKind::set_mode, static_cast<std::uint8_t>(GuideMode::soft)) != hal::SendResult::ok) {
        return 1;
      }
      sent_mode = true;
    }
    if (uploading && !upload_started && ran >= o.upload_at) {
      uploader->start(upload);
      upload_started = true;
    }
    if (uploading && uploader->finished() && !uploader->ok()) {
      std::cerr << "pvg-fwdata app: the upload failed: " << uploader->error() << "\n";
      return 1;
    }
    if (uploading && swapped_at == 0 && app.swaps() == 1) {
      swapped_at = ran;
      swap_step = steps.size() - 1;
    }
    if (uploading && swapped_at != 0 && confirmed_at == 0 && !app.on_trial()) confirmed_at = ran;
    const bool upload_done = !uploading || (confirmed_at != 0 && ran >= confirmed_at + o.after_confirm);
    if (ran >= o.cycles && upload_done) break;
  }
  if (running_from == 0) {
    std::cerr << "pvg-fwdata app: the host app never reached running\n";
    return 1;
  }
  if (uploading && confirmed_at == 0) {
    std::cerr << "pvg-fwdata app: the uploaded image was " << (swapped_at == 0 ? "never swapped in" : "never confirmed")
              << " (upload " << (uploader->ok() ? "done" : "unfinished") << ", last swap: "
              << app::to_string(app.last_swap()) << ")\n";
    return 1;
  }
  run_flash.reset();
  std::remove(run_flash_path.c_str());

  std::string bytes;
  std::size_t at = 0;
  const std::string rx = frames_text(steps, true, bytes, at);
  const std::string tx = frames_text(steps, false, bytes, at);
  std::ostringstream h;
  h << "// Generated by pvg-fwdata app (tools/fwdata/app_trace.cpp): do not edit.\n"
    << "// The controller app on the host (" << o.scalar << " scalar) booted from " << o.image << "\n"
    << "// against simulated CiA 402 drives; every poll at which frames moved or the state changed.\n"
    << "#pragma once\n#include <cstdint>\n\nnamespace pvg_fwapp {\n\n"
    << "struct Frame { std::uint32_t id; std::uint8_t flags; std::uint8_t length; std::uint32_t data_at; };\n"
    << "struct Step { std::uint64_t t_us; std::uint32_t rx_first; std::uint16_t rx_count; std::uint32_t tx_first; "
       "std::uint16_t tx_count; std::uint8_t state; };\n\n"
    << "inline constexpr const char* kScalar = \"" << o.scalar << "\";\n"
    << "inline constexpr int kDrives = " << app.config().drives << ";\n"
    << "inline constexpr std::uint32_t kNominalBps = 1000000, kDataBps = 5000000;\n"
    << "inline constexpr std::uint32_t kRunningCycles = " << o.cycles << ", kModeChangeAt = " << o.mode_change_at
    << ";\n"
    << "inline constexpr bool kUpload = " << (uploading ? "true" : "false") << ";\n"
    << "inline constexpr std::uint32_t kUploadBytes = " << upload.size() << ", kUploadAt = " << o.upload_at
    << ", kConfirmCycles = " << o.confirm_cycles << ";\n"
    << "inline constexpr std::uint32_t kSwapAt = " << swapped_at << ", kConfirmedAt = " << confirmed_at
    << ", kSwapStep = " << swap_step << ";\n"
    << "inline constexpr int kGuidesAfter = " << app.engine().guide_count() << ";\n"
    << "inline constexpr std::uint32_t kHostOverruns = " << app.counter(app::Counter::overrun)
    << ", kHostFeedbackMissing = " << app.counter(app::Counter::feedback_missing) << ";\n"
    << "inline constexpr std::uint32_t kSectorBytes = " << o.sector_bytes << ", kSectors = " << o.sectors
    << ", kProgramUnit = " << o.program_unit << ";\n"
    << "inline constexpr double kTorqueLimitNm[] = {";
  h.precision(17);
  for (const double limit_nm : host::torque_limits_nm(robot)) h << limit_nm << ", ";
  h << "};\n\ninline constexpr Step kSteps[] = {\n";
  std::size_t rx_first = 0, tx_first = 0;
  for (const TraceStep& s : steps) {
    h << "  {" << s.t_us << ", " << rx_first << ", " << s.rx.size() << ", " << tx_first << ", " << s.tx.size() << ", "
      << unsigned(s.state) << "},\n";
    rx_first += s.rx.size();
    tx_first += s.tx.size();
  }
  h << "};\n\ninline constexpr Frame kRx[] = {\n" << rx << "};\n\ninline constexpr Frame kTx[] = {\n" << tx
    << "};\n\ninline constexpr std::uint8_t kBytes[] = {\n" << bytes << "0};\n\n}  // namespace pvg_fwapp\n";
  if (std::string e = host::write_file_atomically(o.output, h.str()); !e.empty()) {
    std::cerr << "pvg-fwdata app: " << e << "\n";
    return 1;
  }
  int low = 0, high = 0;
  for (const TraceStep& st : steps) {
    for (const hal::CanFrame& f : st.tx) {
      can::DriveCommand c;
      std::uint8_t counter = 0;
      for (int n = 1; n <= app.config().drives; ++n) {
        if (can::decode_command(f, app.config().profile, static_cast<can::NodeId>(n), app.config().drives, c, counter) ==
            can::PdoDecode::ok) {
          low = std::min<int>(low, c.torque_permille);
          high = std::max<int>(high, c.torque_permille);
        }
      }
    }
  }
  std::cout << "pvg-fwdata app: " << steps.size() << " steps, " << rx_first << " frames in, " << tx_first
            << " frames out; commanded torques " << low << " .. " << high << " permille\n";
  if (uploading) {
    std::cout << "pvg-fwdata app: uploaded " << upload.size() << " B from running cycle " << o.upload_at
              << ", swapped in at cycle " << swapped_at << " (" << app.engine().guide_count() << " guides), confirmed at "
              << confirmed_at << "; overruns " << app.counter(app::Counter::overrun) << ", feedback missing "
              << app.counter(app::Counter::feedback_missing) << "\n";
  }
  return 0;
}

}  // namespace

int app_trace_main(int argc, char** argv) {
  CLI::App cli{"pvg-fwdata app - the controller app's trace for the firmware app test"};
  Options o;
  cli.add_option("--image", o.image, "packed guide image (pvg pack)")->required()->check(CLI::ExistingFile);
  cli.add_option("--urdf", o.urdf, "robot URDF of the simulated drives (root panda_link0, tip panda_tcp)")
      ->required()
      ->check(CLI::ExistingFile);
  cli.add_option("--flash-out", o.flash_out, "image-flash region to write (slot 0 holds the image)")->required();
  cli.add_option("-o,--output", o.output, "header to write")->required();
  cli.add_option("--scalar", o.scalar, "the firmware's core scalar")->check(CLI::IsMember({"float", "fixed"}));
  cli.add_option("--sector-bytes", o.sector_bytes, "flash sector size [bytes]");
  cli.add_option("--sectors", o.sectors, "flash sectors (two slots of half each)");
  cli.add_option("--program-unit", o.program_unit, "flash program unit [bytes]");
  cli.add_option("--cycles", o.cycles, "running cycles to record")->check(CLI::Range(10, 5000));
  cli.add_option("--upload-guides", o.upload_guides,
                 "the guide set IMAGE was packed from: upload it plus a new guide while the app runs, hot swap")
      ->check(CLI::ExistingFile);
  cli.add_option("--confirm-cycles", o.confirm_cycles, "healthy cycles before the swapped-in image is confirmed")
      ->check(CLI::Range(1, 5000));
  cli.add_option("--push", o.push_n, "amplitude of the scripted push at the tool [N]")->check(CLI::Range(0.0, 100.0));
  CLI11_PARSE(cli, argc, argv);
  o.mode_change_at = o.cycles / 2;

  std::ifstream in(o.image, std::ios::binary);
  const std::vector<std::uint8_t> bytes((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  if (!in.good() && !in.eof()) {
    std::cerr << "pvg-fwdata app: " << o.image << ": cannot read\n";
    return 1;
  }
  host::UrdfChain robot;
  host::UrdfError urdf_error;
  if (!host::load_urdf_chain(o.urdf, "panda_link0", "panda_tcp", robot, urdf_error)) {
    std::cerr << "pvg-fwdata app: " << urdf_error.message << "\n";
    return 1;
  }
  std::vector<std::uint8_t> upload;
  if (!o.upload_guides.empty()) {
    try {
      upload = next_image(o, bytes);
    } catch (const std::exception& e) {
      std::cerr << "pvg-fwdata app: " << e.what() << "\n";
      return 1;
    }
  }
  return o.scalar == "fixed" ? run<fixed::Scalar>(o, robot, bytes, upload) : run<float>(o, robot, bytes, upload);
}

}  // namespace pvg::fwdata
