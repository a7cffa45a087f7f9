// The SDO client that configures one drive at start, one expedited request at a time:
//   read  0x1000 device type        must be a CiA 402 drive (low word 0x0192)
//   read  0x6076 rated torque [mN m] the unit of target torque (‰ of it)
//   write 0x6060 = 10               cyclic synchronous torque
//   write 0x6007 lost-comm reaction
//   write 0x1017 heartbeat time [ms]
//   write 0x1400:05 command deadline [ms] (the drive's EMCY 0x8250 and 0x6007 reaction)
//   write 0x6072 max torque [‰]     the app's torque limit, as a second line in the drive
//   read  0x6061 mode display       must read back 10
// A request unanswered within the timeout is sent once more; a second timeout or an
// abort fails the setup, naming the object.
#pragma once

#include <cstdint>

#include "pvg/can/cia402.hpp"
#include "pvg/can/sdo.hpp"
#include "pvg/hal/can.hpp"
#include "pvg/hal/clock.hpp"

namespace pvg::app {

struct DriveSetupValues {
  can::cia402::LostCommReaction reaction = can::cia402::LostCommReaction::quick_stop;
  std::uint16_t heartbeat_ms = 100;
  std::uint16_t command_timeout_ms = 10;
  std::uint32_t torque_limit_mnm = 87'000;  // becomes 0x6072 once the rated torque is known
};

enum class SetupState : std::uint8_t { idle, in_progress, done, failed };

enum class SetupFailure : std::uint8_t {
  none = 0,
  abort,             // the drive aborted (abort_code says why)
  timeout,           // no answer twice
  not_cia402,        // device type is not a CiA 402 drive
  bad_rated_torque,  // 0x6076 zero, or the torque limit above 32.767 × rated
  mode_not_taken,    // 0x6061 does not read back CST
  unexpected,        // an answer that does not match the request
};

class DriveSetup {
 public:
  void start(can::NodeId node, const DriveSetupValues& v, std::uint32_t timeout_us) noexcept {
    node_ = node;
    values_ = v;
    timeout_us_ = timeout_us;
    step_ = 0;
    state_ = SetupState::in_progress;
    failure_ = SetupFailure::none;
    abort_code_ = 0;
    need_send_ = true;
    retried_ = false;
    timeouts_ = 0;
  }

  // The next request when one is due now (first try or the retry after a timeout).
  bool poll(hal::Micros now, hal::CanFrame& out) noexcept {
    if (state_ != SetupState::in_progress) return false;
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

  void on_response(const can::SdoMessage& m) noexcept {
    if (state_ != SetupState::in_progress || need_send_) return;
    const Step s = kSteps[step_];
    if (!(m.address == s.address)) return;  // a late answer to an earlier request
    if (m.kind == can::SdoKind::abort) {
      abort_code_ = m.value;
      fail(SetupFailure::abort);
      return;
    }
    const bool want_upload = s.upload;
    if ((want_upload && m.kind != can::SdoKind::upload_response) ||
        (!want_upload && m.kind != can::SdoKind::download_response)) {
      fail(SetupFailure::unexpected);
      return;
    }
    if (s.address == can::cia402::object::kDeviceType && (m.value & 0xFFFFu) != 0x0192u) {
      fail(SetupFailure::not_cia402);
      return;
    }
    if (s.address == can::cia402::object::kRatedTorque) {
      rated_torque_mnm_ = m.value;
      if (rated_torque_mnm_ == 0 || std::uint64_t{values_.torque_limit_mnm} * 1000u > 32767ull * rated_torque_mnm_) {
        fail(SetupFailure::bad_rated_torque);
        return;
      }
    }
    if (s.address == can::cia402::object::kModesDisplay &&
        static_cast<std::int8_t>(m.value) != can::cia402::kModeCyclicSyncTorque) {
      fail(SetupFailure::mode_not_taken);
      return;
    }
    ++step_;
    retried_ = false;
    if (step_ >= kStepCount) {
      state_ = SetupState::done;
    } else {
      need_send_ = true;
    }
  }

  SetupState state() const noexcept { return state_; }
  SetupFailure failure() const noexcept { return failure_; }
  std::uint32_t abort_code() const noexcept { return abort_code_; }
  can::SdoAddress current_object() const noexcept { return kSteps[step_ < kStepCount ? step_ : kStepCount - 1].address; }
  std::uint32_t rated_torque_mnm() const noexcept { return rated_torque_mnm_; }
  std::uint32_t timeouts() const noexcept { return timeouts_; }
  // 0x6072 as written: the torque limit in ‰ of rated, rounded up.
  std::uint16_t max_torque_permille() const noexcept {
    if (rated_torque_mnm_ == 0) return 0;
    return static_cast<std::uint16_t>((std::uint64_t{values_.torque_limit_mnm} * 1000u + rated_torque_mnm_ - 1) /
                                      rated_torque_mnm_);
  }

 private:
  struct Step {
    can::SdoAddress address;
    bool upload;
    std::uint8_t size;
  };
  static constexpr int kStepCount = 8;
  static constexpr Step kSteps[kStepCount] = {
      {can::cia402::object::kDeviceType, true, 4},        {can::cia402::object::kRatedTorque, true, 4},
      {can::cia402::object::kModesOfOperation, false, 1}, {can::cia402::object::kLostCommReaction, false, 2},
      {can::cia402::object::kProducerHeartbeat, false, 2}, {can::cia402::object::kRpdoEventTimer, false, 2},
      {can::cia402::object::kMaxTorque, false, 2},        {can::cia402::object::kModesDisplay, true, 1},
  };

  hal::CanFrame request() const noexcept {
    const Step s = kSteps[step_];
    if (s.upload) return can::encode_sdo_upload(node_, s.address);
    std::uint32_t v = 0;
    if (s.address == can::cia402::object::kModesOfOperation) v = static_cast<std::uint32_t>(can::cia402::kModeCyclicSyncTorque);
    if (s.address == can::cia402::object::kLostCommReaction) v = static_cast<std::uint16_t>(values_.reaction);
    if (s.address == can::cia402::object::kProducerHeartbeat) v = values_.heartbeat_ms;
    if (s.address == can::cia402::object::kRpdoEventTimer) v = values_.command_timeout_ms;
    if (s.address == can::cia402::object::kMaxTorque) v = max_torque_permille();
    return can::encode_sdo_download(node_, s.address, v, s.size);
  }
  bool fail(SetupFailure f) noexcept {
    state_ = SetupState::failed;
    failure_ = f;
    return false;
  }

  can::NodeId node_ = 0;
  DriveSetupValues values_{};
  std::uint32_t timeout_us_ = 20'000;
  int step_ = 0;
  SetupState state_ = SetupState::idle;
  SetupFailure failure_ = SetupFailure::none;
  std::uint32_t abort_code_ = 0;
  std::uint32_t rated_torque_mnm_ = 0;
  std::uint32_t timeouts_ = 0;
  hal::Micros sent_at_ = 0;
  bool need_send_ = false;
  bool retried_ = false;
};

}  // namespace pvg::app
