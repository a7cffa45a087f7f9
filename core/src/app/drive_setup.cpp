#include "pvg/app/drive_setup.hpp"

#include "pvg/check.hpp"

namespace pvg::app {
namespace {

namespace obj = can::cia402::object;

// 0x1400:05 on the RPDO of the standard profile: the same object as the pvg-e2e profile's.
static_assert(obj::kRpdoEventTimer.index == can::standard_rpdo(1).communication_index);

}  // namespace

void DriveSetup::add(can::SdoAddress a, bool upload, std::uint8_t size, std::uint32_t value, bool optional) noexcept {
  PVG_DCHECK(count_ < kMaxSetupSteps);
  steps_[static_cast<std::size_t>(count_++)] = {a, upload, size, value, optional, false};
}

void DriveSetup::add_pdo(const can::StandardPdo& pdo, bool e2e) noexcept {
  const std::uint16_t comm = pdo.communication_index, map = pdo.mapping_index;
  add({comm, 1}, false, 4, can::kPdoInvalid | pdo.cob_id);
  add({comm, 2}, false, 1, can::kTransmissionSynchronous);
  add({map, 0}, false, 1, 0);
  std::uint8_t sub = 0;
  if (e2e) {
    for (const can::PdoMapEntry& e : can::mapping::kE2eHeader) add({map, ++sub}, false, 4, e.raw());
  }
  for (int k = 0; k < pdo.dummy_slots; ++k) add({map, ++sub}, false, 4, can::mapping::kDummySlot.raw());
  for (const can::PdoMapEntry& e : pdo.body) add({map, ++sub}, false, 4, e.raw());
  add({map, 0}, false, 1, sub);
  add({comm, 1}, false, 4, pdo.cob_id);
}

void DriveSetup::start(can::NodeId node, const DriveSetupValues& v, std::uint32_t timeout_us) noexcept {
  PVG_DCHECK(node >= 1 && node <= 127 && timeout_us > 0);
  node_ = node;
  values_ = v;
  timeout_us_ = timeout_us;
  count_ = 0;
  add(obj::kDeviceType, true);
  if (v.cyclic == can::CyclicProfile::standard) {
    add(obj::kIdentityVendor, true);
    add(obj::kIdentityProduct, true);
    add(obj::kDeviceName, true, 0, 0, true);
    steps_[static_cast<std::size_t>(count_ - 1)].text = true;
  }
  add(obj::kRatedTorque, true);
  if (v.cyclic == can::CyclicProfile::standard) {
    add_pdo(can::standard_rpdo(node, v.layout.shared_command), v.layout.e2e);
    for (int k = 0; k < can::standard_tpdo_count(v.layout.bus); ++k) {
      add_pdo(can::standard_tpdo(node, v.layout.bus, k), v.layout.e2e);
    }
    if (v.layout.bus == can::BusProfile::fd) {
      const can::StandardPdo unused = can::standard_tpdo(node, can::BusProfile::classic, 1);
      add({unused.communication_index, 1}, false, 4, can::kPdoInvalid | unused.cob_id, true);
    }
    add(obj::kRpdoEventTimer, false, 2, v.command_timeout_ms);
    if (v.si_units) {
      add(obj::kPositionEncoderIncrements, false, 4, v.encoder_increments);
      add(obj::kPositionEncoderMotorRevs, false, 4, 1);
      add(obj::kGearMotorRevs, false, 4, v.gear_num);
      add(obj::kGearShaftRevs, false, 4, v.gear_den);
    }
  }
  add(obj::kModesOfOperation, false, 1, static_cast<std::uint8_t>(can::cia402::kModeCyclicSyncTorque));
  add(obj::kLostCommReaction, false, 2, static_cast<std::uint16_t>(v.reaction));
  add(obj::kProducerHeartbeat, false, 2, v.heartbeat_ms);
  if (v.cyclic == can::CyclicProfile::pvg_e2e) add(obj::kRpdoEventTimer, false, 2, v.command_timeout_ms);
  add(obj::kMaxTorque, false, 2);
  add(obj::kModesDisplay, true);
  step_ = 0;
  state_ = SetupState::in_progress;
  failure_ = SetupFailure::none;
  abort_code_ = 0;
  read_value_ = 0;
  vendor_id_ = product_code_ = 0;
  device_name_length_ = 0;
  text_started_ = false;
  text_client_ = can::SdoClient({.timeout_us = timeout_us});
  need_send_ = true;
  retried_ = false;
  timeouts_ = 0;
}

bool DriveSetup::poll(hal::Micros now, hal::CanFrame& out) noexcept {
  if (state_ != SetupState::in_progress) return false;
  if (text_step()) return poll_text(now, out);
  if (!need_send_ && now - sent_at_ >= timeout_us_) {
    ++timeouts_;
    if (retried_) return fail(SetupFailure::timeout);
    retried_ = true;
    need_send_ = true;
  }
  if (!need_send_) return false;
  need_send_ = false;
  sent_at_ = now;
  out = request();
  return true;
}

// The name's upload: started on the first poll, then the client's frames; its end (done
// or failed) is taken here, after the client sent its last frame (an abort included).
bool DriveSetup::poll_text(hal::Micros now, hal::CanFrame& out) noexcept {
  const SetupStep& s = steps_[static_cast<std::size_t>(step_)];
  if (!text_started_) {
    text_started_ = true;
    need_send_ = false;
    sent_at_ = now;
    (void)text_client_.start_upload(node_, s.address, device_name_, can::SdoProtocol::segmented);
  }
  if (text_client_.poll(now, out)) return true;
  const can::SdoResult& r = text_client_.result();
  if (r.state == can::SdoClientState::done) {
    device_name_length_ = r.bytes;
    next_step();
  } else if (r.state == can::SdoClientState::failed) {
    const bool missing = r.abort_code == can::sdo_abort::kNoObject || r.abort_code == can::sdo_abort::kNoSubindex;
    if ((r.aborted_by == can::SdoAbortSource::server && missing && s.optional) ||
        (r.aborted_by == can::SdoAbortSource::client && r.abort_code == can::sdo_abort::kOutOfMemory)) {
      device_name_length_ = 0;  // none, or longer than kDeviceNameCapacity: left out
      next_step();
    } else if (r.abort_code == can::sdo_abort::kTimeout && r.aborted_by == can::SdoAbortSource::client) {
      ++timeouts_;
      fail(SetupFailure::timeout);
    } else {
      abort_code_ = r.abort_code;
      fail(SetupFailure::abort);
    }
  }
  return false;
}

void DriveSetup::next_step() noexcept {
  ++step_;
  retried_ = false;
  text_started_ = false;
  if (step_ >= count_) {
    state_ = SetupState::done;
  } else {
    need_send_ = true;
  }
}

SdoFrameUse DriveSetup::on_frame(const hal::CanFrame& f) noexcept {
  const bool abort = f.length >= 1 && f.data[0] == can::sdo_cs::kAbort;
  if (text_step() && text_started_) {
    text_client_.on_frame(f);
    return abort ? SdoFrameUse::abort : SdoFrameUse::taken;
  }
  can::SdoMessage m;
  if (!can::decode_sdo(f, true, m)) return SdoFrameUse::malformed;
  on_response(m);
  return m.kind == can::SdoKind::abort ? SdoFrameUse::abort : SdoFrameUse::taken;
}

bool DriveSetup::check(const SetupStep& s, std::uint32_t value) noexcept {
  if (s.address == obj::kDeviceType && (value & 0xFFFFu) != 0x0192u) return fail(SetupFailure::not_cia402);
  if (values_.check_identity && ((s.address == obj::kIdentityVendor && value != values_.vendor_id) ||
                                 (s.address == obj::kIdentityProduct && value != values_.product_code))) {
    return fail(SetupFailure::wrong_identity);
  }
  if (s.address == obj::kIdentityVendor) vendor_id_ = value;
  if (s.address == obj::kIdentityProduct) product_code_ = value;
  if (s.address == obj::kRatedTorque) {
    rated_torque_mnm_ = value;
    if (rated_torque_mnm_ == 0 || std::uint64_t{values_.torque_limit_mnm} * 1000u > 32767ull * rated_torque_mnm_) {
      return fail(SetupFailure::bad_rated_torque);
    }
  }
  if (s.address == obj::kModesDisplay && static_cast<std::int8_t>(value) != can::cia402::kModeCyclicSyncTorque) {
    return fail(SetupFailure::mode_not_taken);
  }
  return true;
}

void DriveSetup::on_response(const can::SdoMessage& m) noexcept {
  if (state_ != SetupState::in_progress || need_send_) return;
  const SetupStep& s = steps_[static_cast<std::size_t>(step_)];
  if (!(m.address == s.address)) return;  // a late answer to an earlier request
  const bool missing = m.value == can::sdo_abort::kNoObject || m.value == can::sdo_abort::kNoSubindex;
  if (m.kind == can::SdoKind::abort && !(s.optional && missing)) {
    abort_code_ = m.value;
    fail(SetupFailure::abort);
    return;
  }
  if (m.kind != can::SdoKind::abort &&
      ((s.upload && m.kind != can::SdoKind::upload_response) || (!s.upload && m.kind != can::SdoKind::download_response))) {
    fail(SetupFailure::unexpected);
    return;
  }
  if (s.upload && m.kind == can::SdoKind::upload_response) {
    read_value_ = m.value;
    if (!check(s, m.value)) return;
  }
  next_step();
}

can::SdoAddress DriveSetup::current_object() const noexcept {
  return steps_[static_cast<std::size_t>(step_ < count_ ? step_ : count_ - 1)].address;
}

std::uint32_t DriveSetup::expected_value() const noexcept {
  const can::SdoAddress a = current_object();
  if (a == obj::kIdentityVendor) return values_.vendor_id;
  if (a == obj::kIdentityProduct) return values_.product_code;
  return 0;
}

std::uint16_t DriveSetup::max_torque_permille() const noexcept {
  if (rated_torque_mnm_ == 0) return 0;
  return static_cast<std::uint16_t>((std::uint64_t{values_.torque_limit_mnm} * 1000u + rated_torque_mnm_ - 1) /
                                    rated_torque_mnm_);
}

hal::CanFrame DriveSetup::request() const noexcept {
  const SetupStep& s = steps_[static_cast<std::size_t>(step_)];
  if (s.upload) return can::encode_sdo_upload(node_, s.address);
  const std::uint32_t v = s.address == obj::kMaxTorque ? max_torque_permille() : s.value;
  return can::encode_sdo_download(node_, s.address, v, s.size);
}

bool DriveSetup::fail(SetupFailure f) noexcept {
  state_ = SetupState::failed;
  failure_ = f;
  return false;
}

LogLine describe_failure(int drive, const DriveSetup& setup) noexcept {
  LogLine l;
  l << "app: drive " << static_cast<std::uint32_t>(drive + 1) << " setup failed at object ";
  l.hex(setup.current_object().index, 4) << ":" << std::uint32_t{setup.current_object().subindex};
  if (setup.failure() == SetupFailure::abort) {
    (l << ": SDO abort ").hex(setup.abort_code(), 8) << " (" << can::sdo_abort_name(setup.abort_code()) << ")";
  }
  if (setup.failure() == SetupFailure::timeout) l << ": no answer";
  if (setup.failure() == SetupFailure::wrong_identity) {
    (l << ": wrong drive: read ").hex(setup.read_value(), 8);
    (l << ", configured ").hex(setup.expected_value(), 8);
  }
  return l;
}

LogLine describe_drive(int drive, const DriveSetup& setup) noexcept {
  LogLine l;
  l << "app: drive " << static_cast<std::uint32_t>(drive + 1) << " is '";
  for (char c : setup.device_name()) {
    const char shown[2] = {c >= ' ' && c <= '~' ? c : '?', 0};
    l << shown;
  }
  (l << "', vendor ").hex(setup.vendor_id(), 8);
  (l << ", product ").hex(setup.product_code(), 8);
  l << ", rated torque " << setup.rated_torque_mnm() << " mN m";
  return l;
}

}  // namespace pvg::app
