#include "pvg/host/sim_drive.hpp"

#include <algorithm>
#include <cmath>
#include <numbers>

#include "pvg/can/emcy.hpp"
#include "pvg/can/standard_pdo.hpp"
#include "pvg/can/sync.hpp"
#include "pvg/host/sdo_server.hpp"

namespace pvg::host {

using can::cia402::Command;
using can::cia402::PowerState;
namespace obj = can::cia402::object;
namespace abort_code = can::sdo_abort;

namespace {
// CiA 301 abort codes of PDO configuration: a mapping written while the PDO is valid, an
// object that cannot be mapped, mapped objects longer than the PDO.
constexpr std::uint32_t kUnsupportedAccess = can::sdo_abort::kUnsupportedAccess;
constexpr std::uint32_t kNotMappable = can::sdo_abort::kNotMappable;
constexpr std::uint32_t kMappingTooLong = can::sdo_abort::kPdoTooLong;

// A dummy entry (CiA 301 §7.4.8.2): a data type index 0x0002..0x0007 and its length [bits],
// or 0 when the entry is not a dummy.
unsigned dummy_bits(const can::PdoMapEntry& e) {
  if (e.object.subindex != 0) return 0;
  switch (e.object.index) {
    case 0x0002: case 0x0005: return 8;
    case 0x0003: case 0x0006: return 16;
    case 0x0004: case 0x0007: return 32;
    default: return 0;
  }
}

bool is_mapping_object(std::uint16_t index) { return (index & 0xFF00u) == 0x1600u || (index & 0xFF00u) == 0x1A00u; }

bool is_pdo_object(std::uint16_t index) {
  return index == 0x1400 || index == 0x1600 || index == 0x1800 || index == 0x1801 || index == 0x1A00 || index == 0x1A01;
}
}  // namespace

std::int32_t sim_counts_per_joint_rev(const DriveSpec& d, std::int32_t fallback) {
  if (d.counts_per_rev == 0 || (d.flags & drive_flag::kSiUnits) != 0 || d.gear_den == 0) return fallback;
  return static_cast<std::int32_t>(std::uint64_t{d.counts_per_rev} * d.gear_num / d.gear_den);
}

// The standard profile's dictionary: values of at most 4 bytes through the drive's own
// sdo_read/sdo_write (which check the catalog and act on the write), strings from the catalog.
class SimDrive::Dictionary final : public ObjectDictionary {
 public:
  explicit Dictionary(SimDrive& drive) : drive_(&drive) {}

  std::uint32_t read(can::SdoAddress a, std::vector<std::uint8_t>& out) override {
    if (const DriveObject* o = drive_->objects_->find(a); o != nullptr && o->size == 0) {
      if (const std::uint32_t code = drive_->objects_->check_read(a); code != 0) return code;
      out.assign(o->text.begin(), o->text.end());
      return 0;
    }
    std::uint32_t v = 0;
    std::uint8_t size = 0;
    if (const std::uint32_t code = drive_->sdo_read(a, v, size); code != 0) return code;
    out.clear();
    for (std::uint8_t i = 0; i < size; ++i) out.push_back(static_cast<std::uint8_t>(v >> (8 * i)));
    return 0;
  }
  std::uint32_t check_write(can::SdoAddress a, std::optional<std::size_t> size) override {
    if (!size) return drive_->objects_->check_write(a, drive_->objects_->find(a) ? drive_->objects_->find(a)->size : 0);
    return drive_->objects_->check_write(a, static_cast<std::uint8_t>(std::min<std::size_t>(*size, 0xFF)));
  }
  std::uint32_t write(can::SdoAddress a, std::span<const std::uint8_t> bytes) override {
    if (bytes.empty() || bytes.size() > 4) return abort_code::kLengthMismatch;  // no writable strings
    std::uint32_t v = 0;
    for (std::size_t i = 0; i < bytes.size(); ++i) v |= std::uint32_t{bytes[i]} << (8 * i);
    return drive_->sdo_write(a, v, static_cast<std::uint8_t>(bytes.size()));
  }

 private:
  SimDrive* drive_;
};

SimDrive::SimDrive(const SimDriveConfig& config, hal::Can& port, DrivePlant& plant, int joint)
    : config_(config), port_(&port), plant_(&plant), joint_(joint),
      objects_(config.objects ? config.objects : std::make_shared<const DriveObjects>(DriveObjects::builtin())) {
  boot_at_us_ = config.boot_delay_us;
  if (config_.cyclic == can::CyclicProfile::standard) {
    dictionary_ = std::make_unique<Dictionary>(*this);
    sdo_server_ = std::make_unique<SdoServer>(config_.node, *dictionary_);
  }
  reset_pdos();
  update_outputs();
}

SimDrive::~SimDrive() = default;

std::uint16_t SimDrive::statusword() const {
  std::uint16_t sw = static_cast<std::uint16_t>(can::cia402::statusword_bits(state_) | can::cia402::status::kRemote);
  if (state_ == PowerState::ready_to_switch_on || state_ == PowerState::switched_on ||
      state_ == PowerState::operation_enabled || state_ == PowerState::quick_stop_active) {
    sw = static_cast<std::uint16_t>(sw | can::cia402::status::kVoltageEnabled);
  }
  if (state_ == PowerState::operation_enabled && mode_ == can::cia402::kModeCyclicSyncTorque) {
    sw = static_cast<std::uint16_t>(sw | can::cia402::status::kFollowsCommand);
  }
  return sw;
}

void SimDrive::send(const hal::CanFrame& f) {
  if (mute_) return;
  (void)port_->send(f);  // a full queue loses the frame, as on a real controller
}

void SimDrive::send_emcy(std::uint16_t code) {
  last_emcy_ = code;
  ++counters_.emcy_sent;
  can::Emergency e;
  e.error_code = code;
  e.error_register = error_register_;
  send(can::encode_emcy(config_.node, e));
}

void SimDrive::reset_application() {
  mode_ = 0;
  factor_ = {};
  reaction_ = can::cia402::LostCommReaction::fault;
  max_torque_permille_ = 1000;
  active_ = {};
  last_controlword_ = 0;
  error_register_ = 0;
  if (state_ != PowerState::not_ready_to_switch_on) state_ = PowerState::switch_on_disabled;
}

void SimDrive::reset_communication(hal::Micros now) {
  heartbeat_ms_ = 0;
  cycle_us_ = 0;
  rpdo_timeout_ms_ = 0;
  booted_ = false;
  boot_at_us_ = now;
  reset_pdos();
  if (sdo_server_) sdo_server_ = std::make_unique<SdoServer>(config_.node, *dictionary_);  // no transfer survives
  nmt_ = can::NmtState::boot_up;
  sync_seen_ = rpdo_seen_ = sync_lost_ = rpdo_lost_ = false;
  have_pending_ = false;
  last_sync_counter_ = 0;
  // No cyclic exchange any more: never keep torque on.
  if (state_ != PowerState::not_ready_to_switch_on && state_ != PowerState::fault) state_ = PowerState::switch_on_disabled;
  active_ = {};
  update_outputs();
}

void SimDrive::power_cycle(hal::Micros now_us) {
  state_ = PowerState::not_ready_to_switch_on;
  reset_application();
  reset_communication(now_us + config_.boot_delay_us);
  next_due_us_ = 0;
}

void SimDrive::inject_fault(std::uint16_t emcy_code) {
  enter_fault(emcy_code);
  update_outputs();
  next_due_us_ = 0;
}

void SimDrive::enter_fault(std::uint16_t emcy_code) {
  if (state_ == PowerState::fault || state_ == PowerState::fault_reaction_active) return;
  state_ = PowerState::fault_reaction_active;
  error_register_ = static_cast<std::uint8_t>(error_register_ | 0x01u | ((emcy_code & 0xFF00u) == 0x8100u ? 0x10u : 0u));
  send_emcy(emcy_code);
}

void SimDrive::lost_communication(std::uint16_t emcy_code) {
  using can::cia402::LostCommReaction;
  switch (reaction_) {
    case LostCommReaction::none: send_emcy(emcy_code); break;
    case LostCommReaction::fault: enter_fault(emcy_code); break;
    case LostCommReaction::disable_voltage:
      send_emcy(emcy_code);
      if (state_ != PowerState::fault && state_ != PowerState::fault_reaction_active) state_ = PowerState::switch_on_disabled;
      break;
    case LostCommReaction::quick_stop:
      send_emcy(emcy_code);
      if (state_ == PowerState::operation_enabled) {
        state_ = PowerState::quick_stop_active;
      } else if (state_ == PowerState::switched_on || state_ == PowerState::ready_to_switch_on) {
        state_ = PowerState::switch_on_disabled;
      }
      break;
  }
  update_outputs();
}

void SimDrive::update_outputs() {
  const bool torque_on = state_ == PowerState::operation_enabled && mode_ == can::cia402::kModeCyclicSyncTorque;
  if (torque_on) {
    const int limit = max_torque_permille_;
    const int permille = std::clamp(static_cast<int>(active_.torque_permille), -limit, limit);
    torque_nm_ = permille * static_cast<double>(config_.rated_torque_mnm) * 1e-6;
  } else {
    torque_nm_ = 0;
  }
  plant_->set_torque(joint_, torque_nm_);
  plant_->set_brake(joint_, state_ != PowerState::operation_enabled);
}

void SimDrive::apply_controlword(std::uint16_t cw) {
  const Command c = can::cia402::decode_command(cw);
  const bool reset_edge = (cw & 0x80u) != 0 && (last_controlword_ & 0x80u) == 0;
  last_controlword_ = cw;
  const bool off = c == Command::disable_voltage || c == Command::quick_stop;
  switch (state_) {
    case PowerState::switch_on_disabled:
      if (c == Command::shutdown) state_ = PowerState::ready_to_switch_on;
      break;
    case PowerState::ready_to_switch_on:
      if (c == Command::switch_on) state_ = PowerState::switched_on;
      else if (c == Command::enable_operation) state_ = PowerState::operation_enabled;  // transitions 3 + 4
      else if (off) state_ = PowerState::switch_on_disabled;
      break;
    case PowerState::switched_on:
      if (c == Command::enable_operation) state_ = PowerState::operation_enabled;
      else if (c == Command::shutdown) state_ = PowerState::ready_to_switch_on;
      else if (off) state_ = PowerState::switch_on_disabled;
      break;
    case PowerState::operation_enabled:
      if (c == Command::switch_on) state_ = PowerState::switched_on;
      else if (c == Command::shutdown) state_ = PowerState::ready_to_switch_on;
      else if (c == Command::disable_voltage) state_ = PowerState::switch_on_disabled;
      else if (c == Command::quick_stop) state_ = PowerState::quick_stop_active;
      break;
    case PowerState::quick_stop_active:
      if (c == Command::disable_voltage) state_ = PowerState::switch_on_disabled;
      break;
    case PowerState::fault:
      if (reset_edge) {
        state_ = PowerState::switch_on_disabled;
        error_register_ = 0;
        sync_lost_ = rpdo_lost_ = false;
        send_emcy(can::emcy_code::kNoError);
      }
      break;
    case PowerState::not_ready_to_switch_on:
    case PowerState::fault_reaction_active: break;
  }
}

std::uint32_t SimDrive::sdo_write(can::SdoAddress a, std::uint32_t v, std::uint8_t size) {
  const auto need = [&](std::uint8_t n) { return size == n; };
  if (config_.cyclic == can::CyclicProfile::standard) {
    if (const std::uint32_t code = objects_->check_write(a, size); code != 0) return code;
    if (is_pdo_object(a.index) && !(a == obj::kRpdoEventTimer)) {
      ++counters_.pdo_config_writes;
      return write_pdo_object(a, v);
    }
    if (a == obj::kE2eCounter || a == obj::kE2eCrc) return 0;  // written by each PDO, not by SDO
    // The factor group: position and velocity from then on in encoder increments per
    // revolution of the output shaft (0x608F:01 / :02 increments per motor revolutions).
    if (a.index == 0x608F || a.index == 0x6091) {
      if (v == 0) return abort_code::kValueRange;
      factor_[static_cast<std::size_t>((a.index == 0x6091 ? 2 : 0) + a.subindex - 1)] = v;
      return 0;
    }
  }
  if (a == obj::kDeviceType || a == obj::kStatusword || a == obj::kModesDisplay || a == obj::kPositionActual ||
      a == obj::kVelocityActual || a == obj::kRatedTorque) {
    return abort_code::kReadOnly;
  }
  if (a == obj::kCommCyclePeriod) {
    if (!need(4)) return abort_code::kLengthMismatch;
    cycle_us_ = v;
  } else if (a == obj::kProducerHeartbeat) {
    if (!need(2)) return abort_code::kLengthMismatch;
    heartbeat_ms_ = static_cast<std::uint16_t>(v);
    next_heartbeat_us_ = 0;
  } else if (a == obj::kRpdoEventTimer) {
    if (!need(2)) return abort_code::kLengthMismatch;
    rpdo_timeout_ms_ = static_cast<std::uint16_t>(v);
  } else if (a == obj::kLostCommReaction) {
    if (!need(2)) return abort_code::kLengthMismatch;
    const auto r = static_cast<std::int16_t>(v);
    if (r < 0 || r > 3) return abort_code::kValueRange;
    reaction_ = static_cast<can::cia402::LostCommReaction>(r);
  } else if (a == obj::kModesOfOperation) {
    if (!need(1)) return abort_code::kLengthMismatch;
    const auto m = static_cast<std::int8_t>(v);
    if (m != 0 && m != can::cia402::kModeCyclicSyncTorque) return abort_code::kValueRange;  // CST only
    mode_ = m;
  } else if (a == obj::kMaxTorque) {
    if (!need(2)) return abort_code::kLengthMismatch;
    if (v > 32767) return abort_code::kValueRange;
    max_torque_permille_ = static_cast<std::int16_t>(v);
  } else if (a == obj::kControlword) {
    if (!need(2)) return abort_code::kLengthMismatch;
    apply_controlword(static_cast<std::uint16_t>(v));
  } else if (a == obj::kTargetTorque) {
    if (!need(2)) return abort_code::kLengthMismatch;
    active_.torque_permille = static_cast<std::int16_t>(v);
  } else if (a.index == obj::kRpdoEventTimer.index || a.index == 0x1000 || a.index == 0x1006 || a.index == 0x1017 ||
             (a.index >= 0x6000 && a.index <= 0x6FFF && a.subindex != 0)) {
    return abort_code::kNoSubindex;
  } else {
    return abort_code::kNoObject;
  }
  update_outputs();
  return 0;
}

std::uint32_t SimDrive::sdo_read(can::SdoAddress a, std::uint32_t& v, std::uint8_t& size) const {
  if (config_.cyclic == can::CyclicProfile::standard) {
    if (const std::uint32_t code = objects_->check_read(a); code != 0) return code;
    size = objects_->find(a)->size;
    if (const Pdo* p = pdo_of(a.index); p != nullptr && !(a == obj::kRpdoEventTimer)) {
      const bool mapping = is_mapping_object(a.index);
      if (mapping) v = a.subindex == 0 ? p->count : p->map[static_cast<std::size_t>(a.subindex - 1)];
      else v = a.subindex == 0 ? (a.index == 0x1400 ? 5u : 2u) : a.subindex == 1 ? p->cob_id : p->transmission;
      return 0;
    }
    if (a.index == 0x1018) {
      const std::uint32_t id[] = {4, config_.vendor_id, config_.product_code, config_.revision, config_.serial};
      v = id[a.subindex];
      return 0;
    }
    if (a.index == 0x1001) { v = error_register_; return 0; }
    if (a.index == 0x608F || a.index == 0x6091) {
      v = factor_[static_cast<std::size_t>((a.index == 0x6091 ? 2 : 0) + a.subindex - 1)];
      return 0;
    }
    if (a == obj::kTorqueActual || a == obj::kE2eCounter || a == obj::kE2eCrc) {
      v = object_value(a);
      return 0;
    }
  }
  if (a == obj::kDeviceType) { v = can::cia402::kDeviceTypeServo; size = 4; }
  else if (a == obj::kCommCyclePeriod) { v = cycle_us_; size = 4; }
  else if (a == obj::kProducerHeartbeat) { v = heartbeat_ms_; size = 2; }
  else if (a == obj::kRpdoEventTimer) { v = rpdo_timeout_ms_; size = 2; }
  else if (a == obj::kLostCommReaction) { v = static_cast<std::uint16_t>(reaction_); size = 2; }
  else if (a == obj::kModesOfOperation || a == obj::kModesDisplay) { v = static_cast<std::uint8_t>(mode_); size = 1; }
  else if (a == obj::kMaxTorque) { v = static_cast<std::uint16_t>(max_torque_permille_); size = 2; }
  else if (a == obj::kRatedTorque) { v = config_.rated_torque_mnm; size = 4; }
  else if (a == obj::kStatusword) { v = statusword(); size = 2; }
  else if (a == obj::kControlword) { v = last_controlword_; size = 2; }
  else if (a == obj::kTargetTorque) { v = static_cast<std::uint16_t>(active_.torque_permille); size = 2; }
  else if (a == obj::kPositionActual) { v = static_cast<std::uint32_t>(position_counts()); size = 4; }
  else if (a == obj::kVelocityActual) { v = static_cast<std::uint32_t>(velocity_counts()); size = 4; }
  else {
    return abort_code::kNoObject;
  }
  return 0;
}

void SimDrive::handle_sdo(const hal::CanFrame& f) {
  ++counters_.sdo_requests;
  if (sdo_server_) {
    for (const hal::CanFrame& answer : sdo_server_->on_frame(f)) {
      if (answer.length >= 1 && answer.data[0] == can::sdo_cs::kAbort) ++counters_.sdo_aborts;
      send(answer);
    }
    return;
  }
  can::SdoMessage m;
  const std::uint32_t response_id = can::id::sdo_response(config_.node);
  if (!can::decode_sdo(f, false, m)) {
    ++counters_.sdo_aborts;
    const auto raw = can::get_record<can::SdoPayload>(f);
    send(can::encode_sdo_abort(response_id, {raw.index, raw.subindex}, abort_code::kBadCommand));
    return;
  }
  std::uint32_t code = 0;
  if (m.kind == can::SdoKind::download_request) {
    code = sdo_write(m.address, m.value, m.size);
    if (code == 0) send(can::encode_sdo_download_response(config_.node, m.address));
  } else if (m.kind == can::SdoKind::upload_request) {
    std::uint32_t v = 0;
    std::uint8_t size = 0;
    code = sdo_read(m.address, v, size);
    if (code == 0) send(can::encode_sdo_upload_response(config_.node, m.address, v, size));
  } else {
    return;  // a client's abort: nothing is in progress with expedited transfers
  }
  if (code != 0) {
    ++counters_.sdo_aborts;
    send(can::encode_sdo_abort(response_id, m.address, code));
  }
}

void SimDrive::handle_nmt(can::NmtCommand cmd, hal::Micros now) {
  const bool was_operational = nmt_ == can::NmtState::operational;
  switch (cmd) {
    case can::NmtCommand::start:
      if (booted_) {
        nmt_ = can::NmtState::operational;
        sync_seen_ = rpdo_seen_ = sync_lost_ = rpdo_lost_ = false;
      }
      break;
    case can::NmtCommand::stop:
      if (booted_) nmt_ = can::NmtState::stopped;
      break;
    case can::NmtCommand::enter_pre_operational:
      if (booted_) nmt_ = can::NmtState::pre_operational;
      break;
    case can::NmtCommand::reset_node:
      reset_application();
      reset_communication(now);
      return;
    case can::NmtCommand::reset_communication: reset_communication(now); return;
  }
  if (was_operational && nmt_ != can::NmtState::operational) lost_communication(can::emcy_code::kCommunication);
}

void SimDrive::on_sync(std::uint8_t counter, hal::Micros now) {
  last_sync_us_ = now;
  sync_seen_ = true;
  sync_lost_ = false;
  if (have_pending_ && pending_counter_ == last_sync_counter_) {
    active_ = pending_;
    ++counters_.commands_applied;
  } else {
    if (have_pending_) ++counters_.stale_counter;
    ++counters_.commands_held;  // keep the command in force
  }
  have_pending_ = false;
  last_sync_counter_ = counter;
  apply_controlword(active_.controlword);
  update_outputs();

  can::DriveFeedback fb;
  fb.statusword = statusword();
  fb.position_counts = position_counts();
  fb.velocity_counts_per_s = velocity_counts();
  last_feedback_ = fb;
  last_feedback_counter_ = counter;
  if (config_.cyclic == can::CyclicProfile::standard) {
    send_standard_feedback(counter);
    ++counters_.feedback_sent;
    return;
  }
  const can::FeedbackFrames frames = can::encode_feedback(config_.profile, config_.node, counter, fb);
  for (int i = 0; i < frames.count; ++i) send(frames.frames[i]);
  ++counters_.feedback_sent;
}

void SimDrive::handle(const hal::CanFrame& f, hal::Micros now) {
  can::NmtCommand cmd;
  can::NodeId target = 0;
  if (can::decode_nmt(f, cmd, target)) {
    if (target == can::kAllNodes || target == config_.node) handle_nmt(cmd, now);
    return;
  }
  if (!booted_) return;
  std::uint8_t sync_counter = 0;
  if (can::decode_sync(f, sync_counter)) {
    if (nmt_ == can::NmtState::operational) on_sync(sync_counter, now);
    return;
  }
  if (f.id == can::id::sdo_request(config_.node)) {
    if (nmt_ != can::NmtState::stopped) handle_sdo(f);
    return;
  }
  if (config_.cyclic == can::CyclicProfile::standard) {
    if ((rpdo_.cob_id & can::kPdoInvalid) == 0 && f.id == (rpdo_.cob_id & 0x7FFu) && !f.extended &&
        nmt_ == can::NmtState::operational && take_standard_command(f)) {
      last_rpdo_us_ = now;
      rpdo_seen_ = true;
      rpdo_lost_ = false;
    }
    return;
  }
  can::DriveCommand c;
  std::uint8_t counter = 0;
  switch (can::decode_command(f, config_.profile, config_.node, config_.drives_on_bus, c, counter)) {
    case can::PdoDecode::ok:
      if (nmt_ != can::NmtState::operational) return;
      pending_ = c;
      pending_counter_ = counter;
      have_pending_ = true;
      last_rpdo_us_ = now;
      rpdo_seen_ = true;
      rpdo_lost_ = false;
      return;
    case can::PdoDecode::wrong_crc: ++counters_.bad_crc; return;
    case can::PdoDecode::wrong_format: ++counters_.bad_format; return;
    case can::PdoDecode::not_mine: return;
  }
}

void SimDrive::poll(hal::Micros now) {
  // Bus-off: this drive can no longer hear its master. Torque off at once.
  const bool bus_off = port_->error_state() == hal::ErrorState::bus_off;
  if (bus_off && !bus_off_seen_) {
    bus_off_seen_ = true;
    enter_fault(can::emcy_code::kCommunication);
    update_outputs();
  } else if (!bus_off && bus_off_seen_) {
    bus_off_seen_ = false;
    send_emcy(can::emcy_code::kBusOffRecovered);
  }

  if (!booted_ && now >= boot_at_us_) {
    booted_ = true;
    nmt_ = can::NmtState::pre_operational;
    if (state_ == PowerState::not_ready_to_switch_on) state_ = PowerState::switch_on_disabled;  // transitions 0, 1
    send(can::encode_heartbeat(config_.node, can::NmtState::boot_up));
    next_heartbeat_us_ = 0;
  }

  hal::CanFrame f;
  while (port_->receive(f)) handle(f, now);

  if (state_ == PowerState::fault_reaction_active) state_ = PowerState::fault;  // reaction done: torque is off
  if (state_ == PowerState::quick_stop_active && plant_->brake(joint_)) state_ = PowerState::switch_on_disabled;

  if (booted_ && heartbeat_ms_ > 0) {
    if (next_heartbeat_us_ == 0) next_heartbeat_us_ = now + 1000ull * heartbeat_ms_;
    if (now >= next_heartbeat_us_) {
      send(can::encode_heartbeat(config_.node, nmt_));
      next_heartbeat_us_ += 1000ull * heartbeat_ms_;
    }
  }
  if (nmt_ == can::NmtState::operational) {
    if (cycle_us_ > 0 && sync_seen_ && !sync_lost_ && now - last_sync_us_ > cycle_us_ + cycle_us_ / 2) {
      sync_lost_ = true;
      ++counters_.sync_timeouts;
      lost_communication(can::emcy_code::kCommunication);
    }
    if (rpdo_timeout_ms_ > 0 && rpdo_seen_ && !rpdo_lost_ && now - last_rpdo_us_ > 1000ull * rpdo_timeout_ms_) {
      rpdo_lost_ = true;
      ++counters_.rpdo_timeouts;
      lost_communication(can::emcy_code::kRpdoTimeout);
    }
  }
  update_outputs();
  schedule();
}

void SimDrive::schedule() {
  constexpr hal::Micros kNever = ~hal::Micros{0};
  if (!booted_) {
    next_due_us_ = boot_at_us_;
    return;
  }
  if (state_ == PowerState::fault_reaction_active || state_ == PowerState::quick_stop_active) {
    next_due_us_ = 0;  // the reaction completes at the next poll; the brake closes with the plant
    return;
  }
  hal::Micros due = kNever;
  if (heartbeat_ms_ > 0) due = next_heartbeat_us_;  // 0: not timed yet, at once
  if (nmt_ == can::NmtState::operational) {  // the deadlines below fire once `now − last > limit`
    if (cycle_us_ > 0 && sync_seen_ && !sync_lost_) due = std::min<hal::Micros>(due, last_sync_us_ + cycle_us_ + cycle_us_ / 2 + 1);
    if (rpdo_timeout_ms_ > 0 && rpdo_seen_ && !rpdo_lost_) {
      due = std::min<hal::Micros>(due, last_rpdo_us_ + 1000ull * rpdo_timeout_ms_ + 1);
    }
  }
  next_due_us_ = due;
}

// ---- standard profile ----

// [counts per rad] first, then the product: the rounding the drive has always had.
std::int32_t SimDrive::position_counts() const {
  const double counts_per_rad = counts_per_joint_rev() / (2 * std::numbers::pi);
  return static_cast<std::int32_t>(std::lround(plant_->position_rad(joint_) * counts_per_rad));
}

std::int32_t SimDrive::velocity_counts() const {
  const double counts_per_rad = counts_per_joint_rev() / (2 * std::numbers::pi);
  return static_cast<std::int32_t>(std::lround(plant_->velocity_radps(joint_) * counts_per_rad));
}

double SimDrive::counts_per_joint_rev() const {
  if (factor_[0] == 0) return config_.counts_per_rev;  // not set over SDO: the drive's own resolution
  return static_cast<double>(factor_[0]) / static_cast<double>(factor_[1] == 0 ? 1 : factor_[1]);
}

void SimDrive::reset_pdos() {
  // CiA 301 predefined connection set; the default mappings are this drive's choice.
  const can::NodeId n = config_.node;
  rpdo_ = Pdo{can::id::rpdo1(n), 0xFF, 1, {can::PdoMapEntry{obj::kControlword, 16}.raw()}};
  tpdo_[0] = Pdo{can::id::tpdo1(n), 0xFF, 1, {can::PdoMapEntry{obj::kStatusword, 16}.raw()}};
  tpdo_[1] = Pdo{can::id::tpdo2(n), 0xFF, 2,
                 {can::PdoMapEntry{obj::kStatusword, 16}.raw(), can::PdoMapEntry{obj::kPositionActual, 32}.raw()}};
}

SimDrive::Pdo* SimDrive::pdo_of(std::uint16_t index) {
  return const_cast<Pdo*>(static_cast<const SimDrive*>(this)->pdo_of(index));
}

const SimDrive::Pdo* SimDrive::pdo_of(std::uint16_t index) const {
  switch (index) {
    case 0x1400: case 0x1600: return &rpdo_;
    case 0x1800: case 0x1A00: return &tpdo_[0];
    case 0x1801: case 0x1A01: return &tpdo_[1];
    default: return nullptr;
  }
}

std::uint32_t SimDrive::check_mapping(const Pdo& p, bool receive) const {
  std::uint32_t bits = 0;
  for (std::uint8_t k = 0; k < p.count; ++k) {
    const can::PdoMapEntry e = can::PdoMapEntry::from_raw(p.map[k]);
    if (const unsigned dummy = dummy_bits(e); dummy != 0) {
      if (!receive || !objects_->dummy_mapping() || e.bits != dummy) return kNotMappable;
      bits += e.bits;
      continue;
    }
    const DriveObject* o = objects_->find(e.object);
    if (o == nullptr) return objects_->has_index(e.object.index) ? abort_code::kNoSubindex : abort_code::kNoObject;
    const bool readable = o->access != ObjectAccess::wo, writable = o->access == ObjectAccess::rw || o->access == ObjectAccess::wo;
    if (!o->mappable || e.bits != 8u * o->size || (receive ? !writable : !readable)) return kNotMappable;
    // The E2E header, when mapped, is the first two bytes: CRC then counter (e2e.hpp).
    if ((e.object == obj::kE2eCrc && k != 0) || (e.object == obj::kE2eCounter && k != 1)) return kNotMappable;
    if (k == 1 && can::PdoMapEntry::from_raw(p.map[0]).object == obj::kE2eCrc && !(e.object == obj::kE2eCounter)) {
      return kNotMappable;
    }
    bits += e.bits;
  }
  const std::uint32_t max_bits = config_.profile == can::BusProfile::fd ? 64u * 8u : 64u;
  return bits > max_bits ? kMappingTooLong : 0;
}

std::uint32_t SimDrive::write_pdo_object(can::SdoAddress a, std::uint32_t v) {
  Pdo& p = *pdo_of(a.index);
  const bool valid = (p.cob_id & can::kPdoInvalid) == 0;
  if (is_mapping_object(a.index)) {
    if (valid) return kUnsupportedAccess;
    if (a.subindex == 0) {
      if (v > p.map.size()) return kMappingTooLong;
      Pdo trial = p;
      trial.count = static_cast<std::uint8_t>(v);
      if (const std::uint32_t code = check_mapping(trial, a.index == 0x1600); code != 0) return code;
      p.count = trial.count;
      return 0;
    }
    if (p.count != 0) return kUnsupportedAccess;  // CiA 301: mapping off (sub 0 = 0) first
    p.map[static_cast<std::size_t>(a.subindex - 1)] = v;
    Pdo one{};
    one.count = 1;
    one.map[0] = v;
    const can::PdoMapEntry e = can::PdoMapEntry::from_raw(v);
    if (e.object == obj::kE2eCounter) return 0;  // its place is checked when the mapping is switched on
    return check_mapping(one, a.index == 0x1600);
  }
  if (a.subindex == 1) {
    const bool becomes_valid = (v & can::kPdoInvalid) == 0;
    if (valid && becomes_valid && (v & 0x7FFu) != (p.cob_id & 0x7FFu)) return abort_code::kValueRange;
    p.cob_id = v;
    p.syncs = 0;
    return 0;
  }
  // Transmission type: synchronous 0..240 or event-driven 254/255 (RPDO), 252..255 (TPDO).
  if (v > 240 && v < (a.index == 0x1400 ? 254u : 252u)) return abort_code::kValueRange;
  p.transmission = static_cast<std::uint8_t>(v);
  return 0;
}

std::uint32_t SimDrive::object_value(can::SdoAddress a) const {
  if (a == obj::kStatusword) return statusword();
  if (a == obj::kControlword) return last_controlword_;
  if (a == obj::kTargetTorque) return static_cast<std::uint16_t>(active_.torque_permille);
  if (a == obj::kPositionActual) return static_cast<std::uint32_t>(position_counts());
  if (a == obj::kVelocityActual) return static_cast<std::uint32_t>(velocity_counts());
  if (a == obj::kTorqueActual) {
    const double permille = torque_nm_ * 1e6 / static_cast<double>(config_.rated_torque_mnm);
    return static_cast<std::uint16_t>(static_cast<std::int16_t>(std::lround(std::clamp(permille, -32768.0, 32767.0))));
  }
  return 0;  // the E2E objects: filled in by the PDO itself
}

void SimDrive::send_standard_feedback(std::uint8_t counter) {
  for (Pdo& p : tpdo_) {
    if ((p.cob_id & can::kPdoInvalid) != 0 || p.transmission == 0 || p.transmission > 240 || p.count == 0) continue;
    if (++p.syncs < p.transmission) continue;
    p.syncs = 0;
    std::size_t bytes = 0;
    for (std::uint8_t k = 0; k < p.count; ++k) bytes += can::PdoMapEntry::from_raw(p.map[k]).bits / 8u;
    hal::CanFrame f = can::pvg_frame(config_.profile, p.cob_id & 0x7FFu, static_cast<std::uint8_t>(bytes));
    std::size_t at = 0;
    for (std::uint8_t k = 0; k < p.count; ++k) {
      const can::PdoMapEntry e = can::PdoMapEntry::from_raw(p.map[k]);
      const std::uint32_t v = object_value(e.object);
      for (unsigned b = 0; b < e.bits / 8u; ++b) f.data[at++] = static_cast<std::uint8_t>(v >> (8u * b));
    }
    if (can::PdoMapEntry::from_raw(p.map[0]).object == obj::kE2eCrc) can::e2e_protect(f, counter);
    send(f);
  }
}

bool SimDrive::take_standard_command(const hal::CanFrame& f) {
  std::size_t bytes = 0;
  for (std::uint8_t k = 0; k < rpdo_.count; ++k) bytes += can::PdoMapEntry::from_raw(rpdo_.map[k]).bits / 8u;
  // CiA 301: bytes beyond the mapped ones are not used (a shared RPDO carries other nodes' slots).
  if (rpdo_.count == 0 || f.fd != (config_.profile == can::BusProfile::fd) || f.length < bytes) {
    ++counters_.bad_format;
    return false;
  }
  const bool e2e = can::PdoMapEntry::from_raw(rpdo_.map[0]).object == obj::kE2eCrc;
  if (e2e && !can::e2e_crc_ok(f)) {
    ++counters_.bad_crc;
    return false;
  }
  can::DriveCommand c = pending_;
  std::size_t at = 0;
  for (std::uint8_t k = 0; k < rpdo_.count; ++k) {
    const can::PdoMapEntry e = can::PdoMapEntry::from_raw(rpdo_.map[k]);
    std::uint32_t v = 0;
    for (unsigned b = 0; b < e.bits / 8u; ++b) v |= std::uint32_t{f.data[at++]} << (8u * b);
    if (e.object == obj::kControlword) c.controlword = static_cast<std::uint16_t>(v);
    if (e.object == obj::kTargetTorque) c.torque_permille = static_cast<std::int16_t>(static_cast<std::uint16_t>(v));
  }
  pending_ = c;
  // Without a counter a command belongs to the cycle of the last SYNC (applied at the next).
  pending_counter_ = e2e ? can::e2e_counter(f) : last_sync_counter_;
  have_pending_ = true;
  return true;
}

}  // namespace pvg::host
