// A progress bar for the long stages (distance matrix, EM). Drawn only when stdout is a
// terminal, so logs and pipes stay clean; safe to advance from several threads.
#pragma once

#include <atomic>
#include <chrono>
#include <cstddef>
#include <mutex>
#include <string>

namespace pvg::host::train {

class Progress {
 public:
  // A bar that draws nothing (the default everywhere a caller passes none).
  Progress() = default;
  // Draws on stdout when `enabled` and stdout is a terminal.
  explicit Progress(bool enabled);
  Progress(const Progress&) = delete;
  Progress& operator=(const Progress&) = delete;
  ~Progress();

  void start(const std::string& label, std::size_t total);
  void advance(std::size_t n = 1);
  void finish();

  bool drawing() const { return drawing_; }

 private:
  void draw(std::size_t done);

  bool drawing_ = false;
  std::string label_;
  std::size_t total_ = 0;
  std::atomic<std::size_t> done_{0};
  std::mutex draw_mutex_;
  std::chrono::steady_clock::time_point last_draw_{};
};

}  // namespace pvg::host::train
