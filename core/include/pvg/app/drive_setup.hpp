// The SDO client that configures one drive at start, one request at a time: expedited
// transfers for the values, a segmented upload (can/sdo_client.hpp) for the device name.
// pvg-e2e profile (pvg's own drives, fixed mapping):
//   read  0x1000 device type        must be a CiA 402 drive (low word 0x0192)
//   read  0x6076 rated torque [mN m] the unit of target torque (‰ of it)
//   write 0x6060 = 10               cyclic synchronous torque
//   write 0x6007 lost-comm reaction
//   write 0x1017 heartbeat time [ms]
//   write 0x1400:05 command deadline [ms] (the drive's EMCY 0x8250 and 0x6007 reaction)
//   write 0x6072 max torque [‰]     the app's torque limit, as a second line in the drive
//   read  0x6061 mode display       must read back 10
// standard profile (any CiA 402 drive; the PDOs of standard_pdo.hpp), after the drive
// was sent to pre-operational:
//   read  0x1000, 0x1018:01 vendor, 0x1018:02 product (checked against the
//         configuration when it names them)
//   read  0x1008 device name        segmented (expedited if the drive chooses); optional:
//         a drive without it is configured all the same, a name longer than
//         kDeviceNameCapacity is aborted by the app (0x05040005) and left out
//   read  0x6076
//   per PDO (RPDO1, TPDO1, and TPDO2 on classic CAN), as CiA 301 §7.4.8 prescribes
//   (the shared RPDO's mapping starts with node − 1 dummy entries):
//     write 0x14xx/0x18xx:01 = 0x80000000 | COB-ID   PDO off while it is changed
//     write            :02 = 1                      synchronous, every SYNC
//     write 0x16xx/0x1Axx:00 = 0                     mapping off
//     write            :01.. = the entries          (standard_pdo.hpp's tables)
//     write            :00 = entry count            mapping on
//     write 0x14xx/0x18xx:01 = COB-ID                PDO on
//   (on fd TPDO2 is switched off: 0x1801:01 = 0x80000280+n, skipped when the drive has no
//   such object), then 0x1400:05, with SI
//   units 0x608F:01/02 and 0x6091:01/02, then 0x6060, 0x6007, 0x1017, 0x6072 as above,
//   and 0x6061 read back.
// A request unanswered within the timeout is sent once more; a second timeout or an
// abort fails the setup, naming the object. The name's upload is not repeated: a
// timeout in it fails the setup.
#pragma once

#include <array>
#include <cstddef>
#include <cstdint>
#include <string_view>

#include "pvg/app/log_line.hpp"
#include "pvg/can/cia402.hpp"
#include "pvg/can/sdo.hpp"
#include "pvg/can/sdo_client.hpp"
#include "pvg/can/standard_pdo.hpp"
#include "pvg/hal/can.hpp"
#include "pvg/hal/clock.hpp"

namespace pvg::app {

struct DriveSetupValues {
  can::cia402::LostCommReaction reaction = can::cia402::LostCommReaction::quick_stop;
  std::uint16_t heartbeat_ms = 100;
  std::uint16_t command_timeout_ms = 10;
  std::uint32_t torque_limit_mnm = 87'000;  // becomes 0x6072 once the rated torque is known
  can::CyclicProfile cyclic = can::CyclicProfile::pvg_e2e;
  can::StandardLayout layout{};  // standard: the drive's PDO format and E2E
  // standard: refuse a drive whose 0x1018 vendor or product differs (when check_identity).
  bool check_identity = false;
  std::uint32_t vendor_id = 0;
  std::uint32_t product_code = 0;
  // standard, SI units: 0x608F:01/02 = encoder increments per motor revolution(s),
  // 0x6091:01/02 = motor : shaft revolutions (config.hpp EncoderUnits::si).
  bool si_units = false;
  std::uint32_t encoder_increments = 0;
  std::uint32_t gear_num = 1, gear_den = 1;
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
  wrong_identity,    // 0x1018 vendor or product code not the configured one (read_value says which)
};

constexpr const char* to_string(SetupFailure f) noexcept {
  switch (f) {
    case SetupFailure::none: return "none";
    case SetupFailure::abort: return "SDO abort";
    case SetupFailure::timeout: return "no answer";
    case SetupFailure::not_cia402: return "not a CiA 402 drive";
    case SetupFailure::bad_rated_torque: return "rated torque zero or too small for the torque limit";
    case SetupFailure::mode_not_taken: return "mode of operation not taken";
    case SetupFailure::unexpected: return "unexpected answer";
    case SetupFailure::wrong_identity: return "wrong drive";
  }
  return "?";
}

// One SDO request of a set-up.
struct SetupStep {
  can::SdoAddress address{};
  bool upload = false;
  std::uint8_t size = 0;     // download: bytes written
  std::uint32_t value = 0;   // download: the value (0x6072's is computed when sent)
  // May be missing: an abort "object / subindex does not exist" skips the step (switching
  // off a TPDO2 that a one-TPDO drive does not have).
  bool optional = false;
  bool text = false;  // upload of a VISIBLE_STRING through the SDO client (0x1008)
};

// The longest sequence: standard, fd, shared command, E2E, SI units, node 15 (52 steps).
inline constexpr int kMaxSetupSteps = 53;
// 0x1008 as kept [bytes]; CiA 301 sets no length, names of real drives are 10–30 characters.
inline constexpr std::size_t kDeviceNameCapacity = 40;

// What one frame on the drive's SDO response ID was, for the bus counters.
enum class SdoFrameUse : std::uint8_t { taken, abort, malformed };

class DriveSetup {
 public:
  void start(can::NodeId node, const DriveSetupValues& v, std::uint32_t timeout_us) noexcept;
  // The next request when one is due now (first try or the retry after a timeout).
  bool poll(hal::Micros now, hal::CanFrame& out) noexcept;
  // A frame on this drive's SDO response ID (0x580 + node): an answer to the expedited
  // request, or a frame of the name's upload (a late answer to an earlier request is ignored).
  SdoFrameUse on_frame(const hal::CanFrame& f) noexcept;

  SetupState state() const noexcept { return state_; }
  SetupFailure failure() const noexcept { return failure_; }
  std::uint32_t abort_code() const noexcept { return abort_code_; }
  can::SdoAddress current_object() const noexcept;
  std::uint32_t read_value() const noexcept { return read_value_; }  // the last value read
  std::uint32_t expected_value() const noexcept;  // wrong_identity: what the configuration names
  int step_count() const noexcept { return count_; }
  const SetupStep& step(int k) const noexcept { return steps_[static_cast<std::size_t>(k)]; }
  std::uint32_t rated_torque_mnm() const noexcept { return rated_torque_mnm_; }
  // 0x1018:01/02 and 0x1008 as read (standard profile; empty name: none, or too long).
  std::uint32_t vendor_id() const noexcept { return vendor_id_; }
  std::uint32_t product_code() const noexcept { return product_code_; }
  std::string_view device_name() const noexcept {
    return {reinterpret_cast<const char*>(device_name_.data()), device_name_length_};
  }
  std::uint32_t timeouts() const noexcept { return timeouts_; }
  // 0x6072 as written: the torque limit in ‰ of rated, rounded up.
  std::uint16_t max_torque_permille() const noexcept;

 private:
  hal::CanFrame request() const noexcept;
  bool fail(SetupFailure f) noexcept;
  void add(can::SdoAddress a, bool upload, std::uint8_t size = 0, std::uint32_t value = 0, bool optional = false) noexcept;
  void add_pdo(const can::StandardPdo& pdo, bool e2e) noexcept;
  bool check(const SetupStep& s, std::uint32_t value) noexcept;
  void on_response(const can::SdoMessage& m) noexcept;
  bool text_step() const noexcept { return state_ == SetupState::in_progress && steps_[static_cast<std::size_t>(step_)].text; }
  bool poll_text(hal::Micros now, hal::CanFrame& out) noexcept;
  void next_step() noexcept;

  can::NodeId node_ = 0;
  DriveSetupValues values_{};
  std::uint32_t timeout_us_ = 20'000;
  std::array<SetupStep, kMaxSetupSteps> steps_{};
  int count_ = 0;
  int step_ = 0;
  std::uint32_t read_value_ = 0;
  SetupState state_ = SetupState::idle;
  SetupFailure failure_ = SetupFailure::none;
  std::uint32_t abort_code_ = 0;
  std::uint32_t rated_torque_mnm_ = 0;
  std::uint32_t vendor_id_ = 0, product_code_ = 0;
  can::SdoClient text_client_{};
  bool text_started_ = false;
  std::array<std::uint8_t, kDeviceNameCapacity> device_name_{};
  std::size_t device_name_length_ = 0;
  std::uint32_t timeouts_ = 0;
  hal::Micros sent_at_ = 0;
  bool need_send_ = false;
  bool retried_ = false;
};

// "app: drive N setup failed at object 0xIIII:S" and why (the abort code, no answer, both
// identity values), for the log.
LogLine describe_failure(int drive, const DriveSetup& setup) noexcept;
// "app: drive N is 'NAME', vendor 0x…, product 0x…, rated torque … mN m" once configured
// (standard profile; the name's bytes outside printable ASCII as '?').
LogLine describe_drive(int drive, const DriveSetup& setup) noexcept;

}  // namespace pvg::app
