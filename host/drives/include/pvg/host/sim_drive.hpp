// A simulated CiA 402 servo drive on a CANopen bus, driving one joint of a JointPlant
// (any DrivePlant) in cyclic synchronous torque mode. It speaks the same frames as the controller
// expects from a real drive (pvg/can/): NMT slave with boot-up and heartbeat, an SDO
// server for its objects (pvg-e2e profile: expedited only; standard profile: the full
// server of sdo_server.hpp over its catalog, so strings such as 0x1008 are read in
// segments), synchronous PDOs (pvg-e2e profile: pvg's fixed
// mapping with the E2E header; standard profile: the PDO communication and mapping
// objects of CiA 301, written by the master, with the objects and access of its catalog,
// drive_objects.hpp), the power state machine driven by the controlword, EMCY on faults, and the
// lost-communication reaction of object 0x6007 when SYNC (0x1006) or its command
// (0x1400:05) stops arriving. It takes any hal::Can, so it runs on the simulated bus
// or on SocketCAN alike.
#pragma once

#include <array>
#include <cstdint>
#include <memory>

#include "pvg/can/cia402.hpp"
#include "pvg/can/nmt.hpp"
#include "pvg/can/pdo.hpp"
#include "pvg/can/sdo.hpp"
#include "pvg/hal/can.hpp"
#include "pvg/hal/clock.hpp"
#include "pvg/host/drive_objects.hpp"
#include "pvg/host/drive_plant.hpp"
#include "pvg/robot/drive_spec.hpp"

namespace pvg::host {

struct SimDriveConfig {
  can::NodeId node = 1;
  int drives_on_bus = 7;                  // slots in the FD command frame
  can::BusProfile profile = can::BusProfile::fd;
  std::uint32_t rated_torque_mnm = 87'000;  // object 0x6076 [mN m]
  std::int32_t counts_per_rev = 1 << 20;    // encoder resolution [counts/rev]
  hal::Micros boot_delay_us = 2'000;        // power-on to boot-up message
  can::CyclicProfile cyclic = can::CyclicProfile::pvg_e2e;
  // Standard profile: the objects it has (null: DriveObjects::builtin()) and its identity
  // 0x1018 (the bundled example EDS files' values by default).
  std::shared_ptr<const DriveObjects> objects;
  std::uint32_t vendor_id = kExampleVendorId;
  std::uint32_t product_code = kExampleProductCode;
  std::uint32_t revision = 0x00010000;
  std::uint32_t serial = 0;

  // host/data/drives/pvg_fd_drive.eds: vendor 0 (no CiA-assigned number), product 0x102.
  static constexpr std::uint32_t kExampleVendorId = 0x00000000;
  static constexpr std::uint32_t kExampleProductCode = 0x00000102;
};

struct SimDriveCounters {
  std::uint32_t commands_applied = 0;   // SYNCs that applied a fresh command
  std::uint32_t commands_held = 0;      // SYNCs with no command for the previous cycle
  std::uint32_t bad_crc = 0;            // command frames failing the E2E check
  std::uint32_t bad_format = 0;         // command frames of the wrong length/format
  std::uint32_t stale_counter = 0;      // command frames for another cycle
  std::uint32_t sync_timeouts = 0;      // 0x1006 watchdog expiries
  std::uint32_t rpdo_timeouts = 0;      // 0x1400:05 deadline expiries
  std::uint32_t sdo_requests = 0;
  std::uint32_t sdo_aborts = 0;
  std::uint32_t emcy_sent = 0;
  std::uint32_t feedback_sent = 0;
  std::uint32_t pdo_config_writes = 0;  // standard profile: writes to PDO communication/mapping objects
};

class SdoServer;

// 0x6064 counts per joint revolution of a simulated drive standing for the drive an image
// names (pvg pack --encoder): counts × gear when the app converts, `fallback` when the
// image names no encoder or the drive converts (it is then told its resolution at
// start-up, 0x608F/0x6091).
std::int32_t sim_counts_per_joint_rev(const DriveSpec& image_drive, std::int32_t fallback);

class SimDrive {
 public:
  SimDrive(const SimDriveConfig& config, hal::Can& port, DrivePlant& plant, int joint);
  ~SimDrive();
  SimDrive(const SimDrive&) = delete;
  SimDrive& operator=(const SimDrive&) = delete;

  // Handles every received frame and the drive's timers at time `now`.
  void poll(hal::Micros now_us);
  // The earliest time at which poll() has something to do when no frame is waiting and
  // the port's bus-off state is the one it last saw (bus_off_seen()): a timer (boot-up,
  // heartbeat, the SYNC and command deadlines) or a reaction in progress (0: at once).
  // The drive is the only writer of its joint's torque and brake, so the outputs it set
  // last still hold. A lockstep rig skips the polls before it (drive_rig.hpp): the
  // bytes on the bus are the same.
  hal::Micros next_due_us() const { return next_due_us_; }
  bool bus_off_seen() const { return bus_off_seen_; }

  can::cia402::PowerState state() const { return state_; }
  can::NmtState nmt_state() const { return nmt_; }
  std::uint16_t statusword() const;
  double torque_nm() const { return torque_nm_; }  // applied to the joint now
  std::int16_t max_torque_permille() const { return max_torque_permille_; }
  std::int8_t mode_of_operation() const { return mode_; }
  can::cia402::LostCommReaction lost_comm_reaction() const { return reaction_; }
  std::uint16_t heartbeat_ms() const { return heartbeat_ms_; }
  std::uint32_t comm_cycle_us() const { return cycle_us_; }
  std::uint16_t rpdo_timeout_ms() const { return rpdo_timeout_ms_; }
  std::uint16_t last_emcy_code() const { return last_emcy_; }
  const SimDriveConfig& config() const { return config_; }
  const SimDriveCounters& counters() const { return counters_; }
  // The feedback the drive sent for SYNC counter c (0 if none yet): what it measured.
  const can::DriveFeedback& sent_feedback() const { return last_feedback_; }
  std::uint8_t sent_feedback_counter() const { return last_feedback_counter_; }

  // Test controls.
  void inject_fault(std::uint16_t emcy_code);  // e.g. over-current: fault reaction → Fault
  void set_mute(bool mute) { mute_ = mute; }   // sends nothing (a cut cable, a dead drive)
  void stop_heartbeat() { heartbeat_ms_ = 0; }  // everything but the heartbeat goes on
  void power_cycle(hal::Micros now_us);        // back to initialising, defaults restored

 private:
  void handle(const hal::CanFrame& f, hal::Micros now);
  void handle_nmt(can::NmtCommand cmd, hal::Micros now);
  void handle_sdo(const hal::CanFrame& f);
  void on_sync(std::uint8_t counter, hal::Micros now);
  void apply_controlword(std::uint16_t cw);
  void lost_communication(std::uint16_t emcy_code);
  void enter_fault(std::uint16_t emcy_code);
  void send_emcy(std::uint16_t code);
  void send(const hal::CanFrame& f);
  void reset_application();  // also forgets the factor group
  void reset_communication(hal::Micros now);
  void update_outputs();
  void schedule();  // next_due_us_ from the timers and the state, after a poll
  // Standard profile.
  struct Pdo {
    std::uint32_t cob_id = 0;        // bit 31: not valid
    std::uint8_t transmission = 0xFF;
    std::uint8_t count = 0;          // mapping sub 0
    std::array<std::uint32_t, 64> map{};  // CiA 301: up to 0x40 entries
    std::uint32_t syncs = 0;         // since the last transmission
  };
  double counts_per_joint_rev() const;  // of 0x6064: the configured resolution, or the factor group's
  std::int32_t position_counts() const;  // 0x6064 now [counts]
  std::int32_t velocity_counts() const;  // 0x606C now [counts/s]
  Pdo* pdo_of(std::uint16_t index);
  const Pdo* pdo_of(std::uint16_t index) const;
  void reset_pdos();
  std::uint32_t write_pdo_object(can::SdoAddress a, std::uint32_t v);
  std::uint32_t check_mapping(const Pdo& p, bool receive) const;
  std::uint32_t object_value(can::SdoAddress a) const;
  void send_standard_feedback(std::uint8_t counter);
  bool take_standard_command(const hal::CanFrame& f);
  std::uint32_t sdo_write(can::SdoAddress a, std::uint32_t value, std::uint8_t size);
  std::uint32_t sdo_read(can::SdoAddress a, std::uint32_t& value, std::uint8_t& size) const;
  class Dictionary;  // the standard profile's objects as the SDO server sees them

  SimDriveConfig config_;
  hal::Can* port_;
  DrivePlant* plant_;
  int joint_;

  // NMT / communication
  can::NmtState nmt_ = can::NmtState::boot_up;
  bool booted_ = false;
  hal::Micros boot_at_us_ = 0;
  hal::Micros next_heartbeat_us_ = 0;
  std::uint16_t heartbeat_ms_ = 0;     // 0x1017
  std::uint32_t cycle_us_ = 0;         // 0x1006
  std::uint16_t rpdo_timeout_ms_ = 0;  // 0x1400:05
  hal::Micros last_sync_us_ = 0;
  hal::Micros last_rpdo_us_ = 0;
  bool sync_seen_ = false, rpdo_seen_ = false;
  bool sync_lost_ = false, rpdo_lost_ = false;
  std::uint8_t last_sync_counter_ = 0;
  bool mute_ = false;
  bool bus_off_seen_ = false;
  hal::Micros next_due_us_ = 0;

  // Pending command (for the cycle of `pending_counter_`) and the one in force.
  bool have_pending_ = false;
  std::uint8_t pending_counter_ = 0;
  can::DriveCommand pending_{};
  can::DriveCommand active_{};

  // CiA 402
  can::cia402::PowerState state_ = can::cia402::PowerState::not_ready_to_switch_on;
  std::int8_t mode_ = 0;                                              // 0x6060
  can::cia402::LostCommReaction reaction_ = can::cia402::LostCommReaction::fault;  // 0x6007 default
  std::int16_t max_torque_permille_ = 1000;                           // 0x6072
  std::uint16_t last_controlword_ = 0;
  std::uint16_t last_emcy_ = 0;
  std::uint8_t error_register_ = 0;
  double torque_nm_ = 0;

  can::DriveFeedback last_feedback_{};
  std::uint8_t last_feedback_counter_ = 0;
  SimDriveCounters counters_{};
  std::shared_ptr<const DriveObjects> objects_;
  std::unique_ptr<Dictionary> dictionary_;  // standard profile
  std::unique_ptr<SdoServer> sdo_server_;
  Pdo rpdo_{};
  std::array<Pdo, 2> tpdo_{};
  // 0x608F:01/02, 0x6091:01/02 as written (0: not written; back to 0 at reset application).
  std::array<std::uint32_t, 4> factor_{};
};

}  // namespace pvg::host
