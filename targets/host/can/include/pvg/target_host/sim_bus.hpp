// An in-process CAN bus for the host target: deterministic, stepped by simulated time.
// Nodes attach and get a SimCanPort (a hal::Can). When the bus is idle, the head
// frames of every port's transmit queue that were queued by then arbitrate: the lowest
// identifier wins (base id first; a standard frame beats an extended one with the same
// base id); ties between ports go to the first attached. A frame occupies the bus for
// its worst-case stuffed duration at the configured bit rates (pvg/can/bit_timing.hpp),
// then every other port receives it. Each port's queue is FIFO, like a SocketCAN qdisc.
// Fault confinement: transmit errors raise the TEC by 8, a success lowers it by 1;
// TEC ≥ 128 error-passive, > 255 bus-off (pending frames dropped), recovery after
// 128 × 11 bit times when enabled.
#pragma once

#include <cstdint>
#include <deque>
#include <functional>
#include <memory>
#include <string>
#include <vector>

#include "pvg/can/bit_timing.hpp"
#include "pvg/hal/can.hpp"
#include "pvg/hal/clock.hpp"
#include "pvg/target_host/sim_faults.hpp"

namespace pvg::target_host {

class SimBus;

class SimCanPort final : public hal::Can {
 public:
  hal::SendResult send(const hal::CanFrame& frame) noexcept override;
  bool receive(hal::CanFrame& frame) noexcept override;
  hal::ErrorState error_state() noexcept override;
  // TEC as the bus models it; REC stays 0 (receiving never fails here); rx_lost: overflows.
  hal::CanErrorCounters error_counters() noexcept override;

  const std::string& name() const { return name_; }
  std::uint32_t tx_error_counter() const { return tec_; }
  std::uint64_t frames_sent() const { return sent_; }
  std::uint64_t frames_received() const { return received_; }
  std::uint64_t rx_overflows() const { return rx_overflows_; }
  std::size_t pending_tx() const { return tx_.size(); }
  std::size_t pending_rx() const { return rx_.size(); }  // received, not yet read
  bool bus_off() const { return bus_off_; }

  // Fault controls for tests.
  void fail_next_transmissions(int n) { failing_tx_ += n; }  // each: error frame, TEC += 8, retry
  void force_bus_off();                                       // as if TEC passed 255
  void set_fd_enabled(bool on) { fd_enabled_ = on; }          // a classic-only controller refuses FD

 private:
  friend class SimBus;
  struct Pending {
    hal::CanFrame frame;
    std::uint64_t queued_ns;
  };
  SimCanPort(SimBus& bus, std::string name, int index) : bus_(&bus), name_(std::move(name)), index_(index) {}
  void enter_bus_off(std::uint64_t now_ns);

  SimBus* bus_;
  std::string name_;
  int index_;
  std::deque<Pending> tx_;
  std::deque<hal::CanFrame> rx_;
  std::uint32_t tec_ = 0;
  bool bus_off_ = false;
  bool fd_enabled_ = true;
  std::uint64_t recover_at_ns_ = 0;
  int failing_tx_ = 0;
  std::uint64_t sent_ = 0, received_ = 0, rx_overflows_ = 0;
};

struct SimBusConfig {
  can::BitRates rates{};
  std::size_t tx_queue_depth = 64;   // frames per port
  std::size_t rx_queue_depth = 512;  // frames per port
  bool auto_recover_bus_off = true;
};

// One frame as it went over the bus.
struct BusTraceEntry {
  std::uint64_t start_ns = 0;
  std::uint64_t end_ns = 0;
  std::string sender;  // port name ("intruder" for injected frames)
  hal::CanFrame frame{};
  bool error = false;  // an attempt destroyed by an error frame (retransmitted)
};

struct BusStats {
  std::uint64_t frames = 0;        // successful transmissions
  std::uint64_t error_frames = 0;  // failed attempts
  std::uint64_t busy_ns = 0;       // bus time used, including failed attempts
  std::uint64_t since_ns = 0;      // start of the statistics window
  std::uint64_t until_ns = 0;      // bus time now
  double load() const {            // busy fraction of the window
    return until_ns > since_ns ? static_cast<double>(busy_ns) / static_cast<double>(until_ns - since_ns) : 0.0;
  }
};

class SimBus {
 public:
  explicit SimBus(SimBusConfig config = {});
  SimBus(const SimBus&) = delete;
  SimBus& operator=(const SimBus&) = delete;

  // The port lives as long as the bus.
  SimCanPort& attach(const std::string& name);

  // Runs the bus up to bus time t (never backwards): arbitration, transmissions,
  // deliveries, deferred (delayed) deliveries, bus-off recovery.
  void advance_to(std::uint64_t t_ns);
  std::uint64_t now_ns() const { return now_ns_; }
  const SimBusConfig& config() const { return config_; }
  // Deliveries and bus-off changes so far: a node that finds it unchanged since it last
  // drained its port has nothing new on it (lockstep rigs skip idle nodes by it).
  std::uint64_t port_events() const { return port_events_; }

  BusStats stats() const;
  void reset_stats();

  void add_fault(const FaultRule& rule) { rules_.push_back(rule); }
  const std::vector<FaultEvent>& fault_events() const { return fault_events_; }

  // Called for every transmission attempt, in bus order.
  void set_monitor(std::function<void(const BusTraceEntry&)> monitor) { monitor_ = std::move(monitor); }

 private:
  friend class SimCanPort;
  struct InFlight {
    bool active = false;
    int port = -1;  // -1: the intruder
    hal::CanFrame frame{};
    std::uint64_t start_ns = 0, end_ns = 0;
    bool error = false;
  };
  struct Deferred {
    std::uint64_t at_ns;
    std::uint64_t seq;
    int sender;
    hal::CanFrame frame;
  };

  bool start_next(std::uint64_t limit_ns);
  void finish(const InFlight& f);
  void deliver(int sender, const hal::CanFrame& frame);
  void apply_faults(int sender, const hal::CanFrame& frame, std::uint64_t end_ns);
  void flush_deferred(std::uint64_t upto_ns);
  void defer(std::uint64_t at_ns, int sender, const hal::CanFrame& frame);

  SimBusConfig config_;
  std::vector<std::unique_ptr<SimCanPort>> ports_;
  std::deque<SimCanPort::Pending> intruder_tx_;
  std::size_t queued_ = 0;  // frames in every transmit queue, the intruder's included
  std::uint64_t port_events_ = 0;
  int bus_off_ports_ = 0;
  std::uint64_t now_ns_ = 0;
  std::uint64_t free_at_ns_ = 0;
  InFlight in_flight_;
  std::vector<Deferred> deferred_;
  std::uint64_t deferred_seq_ = 0;
  std::vector<FaultRule> rules_;
  std::vector<FaultEvent> fault_events_;
  struct Held {
    std::uint32_t id;
    int sender;
    hal::CanFrame frame;
  };
  std::vector<Held> held_;  // wrong_sequence: waiting for the next frame with the same id
  std::function<void(const BusTraceEntry&)> monitor_;
  BusStats stats_{};
};

// A hal::Clock that reads the bus's simulated time.
class SimClock final : public hal::Clock {
 public:
  explicit SimClock(const SimBus& bus) : bus_(&bus) {}
  hal::Micros now_us() noexcept override { return bus_->now_ns() / 1000u; }

 private:
  const SimBus* bus_;
};

}  // namespace pvg::target_host
