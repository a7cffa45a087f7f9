// Cuts demonstrations out of a stream of tool positions, as `pvg record` and `pvg teach`
// receive them from the controller's tool telemetry (docs/teaching.md).
//
// The stream is split at rests: the hand within `still_radius_m` of one point for at
// least `rest_s`. Each motion between two rests is a candidate, kept with the rests on
// either side (training trims them, host/train/trim.hpp, with the same radius). Which
// candidates become demonstrations:
//   Start::escape  those during which the app reported an escape (soft mode, every
//                  weight low: app/escape_watch.hpp). The way back to the start passes
//                  the old guides, so it re-arms the escape event without raising it,
//                  and is not recorded.
//   Start::motion  every one (use it in zero mode; the way back counts too).
// Candidates shorter than `min_motion_s` (a bump, a tremor) are dropped with a note.
// A jump in the stream (no sample for `max_gap_s`, or a step faster than
// `max_speed_mps`: lost telemetry, a reset, a simulated episode's restart) ends the
// candidate there, judged as above, and the next one starts at the next rest.
#pragma once

#include <Eigen/Core>
#include <cstddef>
#include <string>
#include <vector>

#include "pvg/host/train/demonstration.hpp"

namespace pvg::host::train {

struct RecorderOptions {
  enum class Start { escape, motion };
  Start start = Start::escape;
  double still_radius_m = 0.005;  // training's default (TrainOptions::kDefaultStillRadiusM)
  double rest_s = 0.5;            // a rest is this long within the radius [s]
  double min_motion_s = 0.5;      // shorter candidates are not demonstrations [s]
  double max_gap_s = 0.5;         // a longer gap between samples is a jump [s]
  double max_speed_mps = 3.0;     // a faster step between samples is a jump [m/s]
  int count = 1;                  // demonstrations to record; 0: no limit
  std::string name = "demo";      // demonstration k is "<name>_<k>" (k from 1)
};

class DemoRecorder {
 public:
  explicit DemoRecorder(RecorderOptions options);

  // One tool position at time t [s] (non-decreasing; a repeated time is ignored).
  void add_sample(double t_s, const Eigen::Vector3d& position_m);
  // The app reported an escape at time t [s].
  void add_escape(double t_s);
  // The stream ended: a candidate still in motion is not a whole demonstration and is
  // dropped (with a note); one that has come to rest is judged.
  void finish();

  bool done() const { return options_.count > 0 && static_cast<int>(demos_.size()) >= options_.count; }
  const std::vector<Demonstration>& demonstrations() const { return demos_; }
  const std::vector<std::string>& notes() const { return notes_; }
  std::size_t samples() const { return samples_; }
  int escapes() const { return escapes_; }

 private:
  void close_candidate(std::size_t end);  // samples [0, end] are one candidate
  void restart();                         // nothing open: wait for the next rest

  RecorderOptions options_;
  std::vector<double> t_;              // the candidate so far: from the start of its first rest
  std::vector<Eigen::Vector3d> p_;
  std::size_t anchor_ = 0;             // index of the point the hand may be resting at
  bool started_ = false;               // the hand has been seen at rest (a candidate is open)
  bool moved_ = false;                 // the hand left the candidate's first rest
  bool escaped_ = false;               // an escape arrived during this candidate
  std::vector<Demonstration> demos_;
  std::vector<std::string> notes_;
  std::size_t samples_ = 0;
  int escapes_ = 0;
};

}  // namespace pvg::host::train
