// The joint drives as the app's CANopen master sees them, independent of the scalar:
//
//   start-up   NMT reset communication to all, every drive's boot-up, the SDO set-up of
//              every drive in parallel (drive_setup.hpp), NMT start
//   receive    feedback PDOs (E2E checked, assembled per cycle), heartbeats, EMCY, SDO
//              responses; every frame that is not the drives' is left to the caller
//              (standard profile: each drive first sent to pre-operational)
//   cycle      SYNC every period (missed ones counted, never sent in a burst); a cycle
//              closes when every drive's feedback is in, at the feedback deadline, or when
//              the next SYNC is due; the drives' CiA 402 states from their statuswords
//   commands   controlword and target torque of every drive, one frame per profile rule
//
// The values of each closed cycle go into a CycleRecord the caller owns (the app's cycle
// report). What a drive's frames mean for the app (a reboot, an emergency) comes back
// as an Event; the app decides what to latch.
#pragma once

#include <array>
#include <cstdint>

#include "pvg/app/bus_port.hpp"
#include "pvg/app/counters.hpp"
#include "pvg/app/drive_setup.hpp"
#include "pvg/app/log_line.hpp"
#include "pvg/app/torque_output.hpp"
#include "pvg/app_state.hpp"
#include "pvg/can/cia402.hpp"
#include "pvg/can/nmt.hpp"
#include "pvg/can/pdo.hpp"
#include "pvg/check.hpp"
#include "pvg/hal/clock.hpp"
#include "pvg/limits.hpp"

namespace pvg::app {

inline constexpr int kMaxDrives = config::kMaxDof;  // the build's joint limit: one drive per joint

// What happened in a processed cycle, apart from the scalar values.
struct CycleRecord {
  std::uint32_t index = 0;         // processed cycles since start
  std::uint8_t sync_counter = 0;
  hal::Micros sync_us = 0;         // when its SYNC was sent
  hal::Micros processed_us = 0;
  bool complete = false;           // every drive's feedback was in
  bool ticked = false;             // the engine ran on it
  int missing_run = 0;             // consecutive cycles with feedback missing
  std::array<std::int16_t, kMaxDrives> torque_permille{};  // the command sent
  std::array<std::uint16_t, kMaxDrives> controlword{};
};

class DriveBus {
 public:
  struct Drive {
    DriveSetup setup{};
    bool booted = false;
    can::NmtState nmt = can::NmtState::boot_up;
    hal::Micros last_heartbeat_us = 0;
    can::cia402::PowerState power = can::cia402::PowerState::not_ready_to_switch_on;
    std::uint16_t controlword = 0;
    std::uint32_t rated_mnm = 0;
    PermilleLimits limits{};
    std::uint8_t parts_current = 0;   // feedback parts received for the open/last cycle
    std::uint8_t parts_previous = 0;  // for the cycle before
    can::DriveFeedback feedback{};    // values of the current cycle
    std::int16_t torque_actual_permille = 0;  // 0x6077 (standard profile) [‰ of rated]
    bool e2e = true;                  // its PDOs carry the E2E header (always on pvg-e2e)
    bool conflict = false;            // two different copies of its feedback this cycle
    std::uint8_t parts_stored = 0;    // parts whose values `feedback` holds for this cycle (a second copy is compared)
    std::uint16_t last_emcy = 0;
  };

  // A drive frame the app reacts to.
  struct Event {
    // duplicate_feedback: a second, different copy of a drive's feedback for one cycle
    // (that cycle is not complete, so neither copy reaches the engine); foreign_frame: a
    // frame on an identifier only the app sends (can/app_ids.hpp), not acted on.
    enum class Kind : std::uint8_t { not_mine, consumed, heartbeat, emergency, duplicate_feedback, foreign_frame };
    Kind kind = Kind::not_mine;
    int drive = -1;                            // 0-based
    can::NmtState nmt = can::NmtState::boot_up;  // heartbeat
    std::uint16_t emcy_code = 0;               // emergency (non-zero)
  };

  DriveBus(BusPort& port, Counters& counters, CycleRecord& record) noexcept
      : port_(&port), counters_(&counters), record_(&record) {}

  // ---- start-up ----
  // Forgets every drive and sends NMT reset communication to all nodes.
  void reset(int drives, can::BusProfile profile, std::uint32_t period_us, std::uint32_t deadline_us,
             can::CyclicProfile cyclic = can::CyclicProfile::pvg_e2e) noexcept;
  void mark_booted(int drive) noexcept {
    PVG_DCHECK(drive >= 0 && drive < count_);
    drives_[idx(drive)].booted = true;
  }
  int first_not_booted() const noexcept;  // −1: every drive has booted
  void start_setup(int drive, const DriveSetupValues& values, std::uint32_t timeout_us) noexcept;
  // Sends the set-up requests that are due. Returns the first drive whose set-up failed,
  // or −1; `done` says whether every drive's set-up is complete.
  int poll_setup(hal::Micros now, bool& done) noexcept;
  // After the set-up: each drive's rated torque becomes its unit, `limits` its command limits.
  void set_command_limits(int drive, const PermilleLimits& limits) noexcept;
  // NMT start to all; SYNC from now on; heartbeats are timed from now.
  void start_cyclic(hal::Micros now) noexcept;

  // ---- receive ----
  Event on_frame(const hal::CanFrame& f, hal::Micros now) noexcept;

  // ---- cycle ----
  // Closes the open cycle when it is due; true when it did (the record is filled; a cycle
  // with feedback missing is counted, and so is the run of them). Polled often: the
  // common "nothing due" answer is inline.
  bool close_cycle_if_due(hal::Micros now) noexcept { return cycle_open_ && close_cycle(now); }
  void forget_missing_feedback() noexcept { missing_run_ = 0; }  // the host re-enabled the drives
  // Sends SYNC when it is due, opening the next cycle.
  void open_cycle_if_due(hal::Micros now) noexcept {
    if (sync_started_ && now >= next_sync_us_) open_cycle(now);
  }
  // The first drive whose heartbeat was not heard within the timeout (counted as
  // heartbeat_lost), or −1.
  int check_heartbeats(hal::Micros now, std::uint64_t timeout_us) noexcept;
  int first_not_enabled() const noexcept;  // −1: every drive in Operation Enabled
  std::uint8_t enabled_mask() const noexcept;  // bit j: drive j Operation Enabled (first 8)

  // ---- commands (the record's torques, the drives' controlwords) ----
  void command_operation_enabled() noexcept;  // every drive: enable operation
  void step_towards_enabled() noexcept;       // every drive one CiA 402 step up
  // Disabled: towards Switched On; fault: quick stop. No torque either way.
  void command_quiet(bool fault) noexcept;
  void send_commands() noexcept;

  int drives() const noexcept { return count_; }
  const Drive& drive(int j) const noexcept { return drives_[idx(j)]; }
  bool cyclic_running() const noexcept { return sync_started_; }
  std::uint32_t period_us() const noexcept { return period_us_; }

 private:
  static constexpr std::size_t idx(int j) noexcept { return static_cast<std::size_t>(j); }
  // False when the piece contradicts a copy already received for its cycle.
  bool on_feedback(const can::FeedbackPiece& p, std::int16_t torque_permille = 0) noexcept;
  bool same_values(const Drive& d, const can::FeedbackPiece& p, std::int16_t torque_permille) const noexcept;
  bool close_cycle(hal::Micros now) noexcept;
  void open_cycle(hal::Micros now) noexcept;

  BusPort* port_;
  Counters* counters_;
  CycleRecord* record_;
  std::array<Drive, kMaxDrives> drives_{};
  int count_ = 0;
  can::BusProfile profile_ = can::BusProfile::fd;
  can::CyclicProfile cyclic_ = can::CyclicProfile::pvg_e2e;
  bool shared_command_ = false;  // standard on fd: one RPDO frame for all drives
  std::uint32_t period_us_ = 1000;
  std::uint32_t deadline_us_ = 800;
  bool sync_started_ = false;
  hal::Micros next_sync_us_ = 0;
  hal::Micros sync_sent_us_ = 0;
  std::uint8_t sync_counter_ = 0;
  bool cycle_open_ = false;
  int missing_run_ = 0;
};

// "app: EMCY from drive N: 0xCODE", for the log.
LogLine describe_emergency(const DriveBus::Event& ev) noexcept;

// The fault a drive's frame means for the app in `state` (none: no fault):
//   boot-up once cyclic     the drive rebooted under the app        drive_fault
//   NMT state not operational, running or disabled                  drive_fault
//     (while enabling, a heartbeat sent just before the drive saw NMT start may still arrive)
//   EMCY while enabling or running                                  emergency
//   two different copies of one drive's feedback in a cycle, once cyclic   duplicate_feedback
//   a frame on an identifier only the app sends, in any state       foreign_sender
constexpr FaultCause fault_of(const DriveBus::Event& ev, AppState state, bool cyclic_running) noexcept {
  using Kind = DriveBus::Event::Kind;
  if (ev.kind == Kind::heartbeat) {
    if (ev.nmt == can::NmtState::boot_up) {
      return cyclic_running && state != AppState::resetting_nodes && state != AppState::fault ? FaultCause::drive_fault
                                                                                              : FaultCause::none;
    }
    const bool watched = state == AppState::running || state == AppState::disabled;
    return ev.nmt != can::NmtState::operational && watched ? FaultCause::drive_fault : FaultCause::none;
  }
  if (ev.kind == Kind::emergency && (state == AppState::enabling_drives || state == AppState::running)) {
    return FaultCause::emergency;
  }
  if (ev.kind == Kind::duplicate_feedback && cyclic_running) return FaultCause::duplicate_feedback;
  if (ev.kind == Kind::foreign_frame) return FaultCause::foreign_sender;
  return FaultCause::none;
}

}  // namespace pvg::app
