#include "pvg/host/train/demo_recorder.hpp"

#include <cstdio>
#include <utility>

#include "pvg/host/train/trim.hpp"

namespace pvg::host::train {

namespace {
std::string seconds(double t) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.2f", t);
  return buf;
}
}  // namespace

DemoRecorder::DemoRecorder(RecorderOptions options) : options_(std::move(options)) {}

void DemoRecorder::add_escape(double t_s) {
  ++escapes_;
  if (!started_) {
    notes_.push_back("escape at t = " + seconds(t_s) + " s before the hand first came to rest: not counted");
    return;
  }
  escaped_ = true;
}

void DemoRecorder::add_sample(double t_s, const Eigen::Vector3d& position_m) {
  if (done() || (!t_.empty() && !(t_s > t_.back()))) return;
  if (!t_.empty()) {
    const double dt = t_s - t_.back();
    if (dt > options_.max_gap_s || (position_m - p_.back()).norm() > options_.max_speed_mps * dt + options_.still_radius_m) {
      if (started_ && moved_) {
        notes_.push_back("the stream jumped at t = " + seconds(t_s) + " s: the motion before it ends there");
        close_candidate(t_.size() - 1);
      }
      restart();
    }
  }
  ++samples_;
  t_.push_back(t_s);
  p_.push_back(position_m);
  const std::size_t now = t_.size() - 1;
  if ((position_m - p_[anchor_]).norm() > options_.still_radius_m) {
    anchor_ = now;  // not resting where it was: maybe resting here
    if (started_) moved_ = true;
    return;
  }
  if (t_s - t_[anchor_] < options_.rest_s) return;
  // At rest since anchor_.
  if (!started_ || !moved_) {
    // Still in the first rest: keep only its last rest_s, so a long pause costs nothing.
    std::size_t keep = 0;
    while (keep + 1 < now && t_[keep + 1] <= t_s - options_.rest_s) ++keep;
    if (keep > 0) {
      t_.erase(t_.begin(), t_.begin() + static_cast<std::ptrdiff_t>(keep));
      p_.erase(p_.begin(), p_.begin() + static_cast<std::ptrdiff_t>(keep));
      anchor_ = anchor_ > keep ? anchor_ - keep : 0;
    }
    if (!started_) escaped_ = false;
    started_ = true;
    return;
  }
  close_candidate(now);
  // The rest that ended this candidate starts the next one.
  t_.erase(t_.begin(), t_.begin() + static_cast<std::ptrdiff_t>(anchor_));
  p_.erase(p_.begin(), p_.begin() + static_cast<std::ptrdiff_t>(anchor_));
  anchor_ = 0;
  moved_ = false;
  escaped_ = false;
}

void DemoRecorder::finish() {
  if (started_ && moved_ && !done()) {
    notes_.push_back("the hand was still moving at the end (from t = " + seconds(t_.front()) +
                     " s): not a whole demonstration, not recorded");
  }
  restart();
}

void DemoRecorder::restart() {
  t_.clear();
  p_.clear();
  anchor_ = 0;
  started_ = false;
  moved_ = false;
  escaped_ = false;
}

void DemoRecorder::close_candidate(std::size_t end) {
  Demonstration d;
  d.name = options_.name + "_" + std::to_string(demos_.size() + 1);
  d.source = "tool telemetry";
  d.time_s.assign(t_.begin(), t_.begin() + static_cast<std::ptrdiff_t>(end + 1));
  d.position_m.assign(p_.begin(), p_.begin() + static_cast<std::ptrdiff_t>(end + 1));
  const StillTrim cut = find_still_ends(d, options_.still_radius_m);
  const double motion_s = d.time_s[cut.last] - d.time_s[cut.first];
  const std::string span = "motion at t = " + seconds(d.time_s[cut.first]) + " .. " + seconds(d.time_s[cut.last]) + " s";
  if (options_.start == RecorderOptions::Start::escape && !escaped_) {
    notes_.push_back(span + " without an escape: not recorded");
  } else if (motion_s < options_.min_motion_s) {
    notes_.push_back(span + " shorter than " + seconds(options_.min_motion_s) + " s: not recorded");
  } else {
    demos_.push_back(std::move(d));
  }
}

}  // namespace pvg::host::train
