#include "pvg/host/train/progress.hpp"

#include <unistd.h>

#include <cstdio>

namespace pvg::host::train {

namespace {
constexpr int kBarWidth = 30;
constexpr auto kRedrawPeriod = std::chrono::milliseconds(100);
}  // namespace

Progress::Progress(bool enabled) : drawing_(enabled && ::isatty(STDOUT_FILENO) == 1) {}

Progress::~Progress() { finish(); }

void Progress::start(const std::string& label, std::size_t total) {
  finish();
  label_ = label;
  total_ = total;
  done_ = 0;
  last_draw_ = {};
  if (drawing_) draw(0);
}

void Progress::advance(std::size_t n) {
  const std::size_t done = done_.fetch_add(n) + n;
  if (!drawing_) return;
  std::unique_lock<std::mutex> lock(draw_mutex_, std::try_to_lock);
  if (!lock.owns_lock()) return;  // another thread is drawing; skip this update
  const auto now = std::chrono::steady_clock::now();
  if (now - last_draw_ < kRedrawPeriod && done < total_) return;
  last_draw_ = now;
  draw(done);
}

void Progress::finish() {
  if (!drawing_ || total_ == 0) return;
  const std::lock_guard<std::mutex> lock(draw_mutex_);
  std::printf("\r\033[K");
  std::fflush(stdout);
  total_ = 0;
}

void Progress::draw(std::size_t done) {
  if (total_ == 0) return;
  const double frac = static_cast<double>(done > total_ ? total_ : done) / static_cast<double>(total_);
  const int filled = static_cast<int>(frac * kBarWidth);
  std::printf("\r%-24s [", label_.c_str());
  for (int i = 0; i < kBarWidth; ++i) std::putchar(i < filled ? '#' : '.');
  std::printf("] %3d%%", static_cast<int>(frac * 100.0));
  std::fflush(stdout);
}

}  // namespace pvg::host::train
