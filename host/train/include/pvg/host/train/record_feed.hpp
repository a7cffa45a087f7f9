// The controller's frames that teaching listens to, fed into a DemoRecorder: the tool
// position telemetry (0x693) as samples, the escape event (0x697, event 2) as escapes.
// Shared by `pvg record`, `pvg teach` and the lockstep VI-C of `pvg experiment paper`;
// frames are decoded with the core's decoders.
#pragma once

#include <Eigen/Core>
#include <cstdint>

#include "pvg/can/host_link.hpp"
#include "pvg/host/train/demo_recorder.hpp"

namespace pvg::host::train {

struct RecordFeed {
  can::BusProfile profile = can::BusProfile::fd;
  std::uint64_t tool_frames = 0;
  std::uint64_t bad_frames = 0;  // on a teaching ID, but a wrong length or CRC

  void feed(DemoRecorder& recorder, const hal::CanFrame& f, double t_s) {
    if (f.id == can::id::kHostToolPosition) {
      can::HostToolPosition m;
      if (can::decode_host_tool_position(f, profile, m) != can::HostDecode::ok) {
        ++bad_frames;
        return;
      }
      ++tool_frames;
      recorder.add_sample(t_s, Eigen::Vector3d(m.position_decimm[0] * can::kToolPositionUnitM,
                                               m.position_decimm[1] * can::kToolPositionUnitM,
                                               m.position_decimm[2] * can::kToolPositionUnitM));
    } else if (f.id == can::id::kHostEvent) {
      can::HostEventMessage e;
      if (can::decode_host_event(f, profile, e) != can::HostDecode::ok) {
        ++bad_frames;
        return;
      }
      if (e.event == can::HostEvent::escape) recorder.add_escape(t_s);
    }
  }
};

}  // namespace pvg::host::train
