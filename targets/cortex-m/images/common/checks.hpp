// Pass/fail bookkeeping of a test image: each check prints a line when it fails (and,
// if asked, when it passes); summary() prints "N passed, N failed", the line CI reads,
// and returns the failed count for main to return as the exit status.
#pragma once

#include <cstdint>

#include "pvg/cortexm/console.hpp"

namespace pvg::image_test {

class Checks {
 public:
  explicit constexpr Checks(bool verbose) noexcept : verbose_(verbose) {}

  bool check(bool ok, const char* what) noexcept {
    if (ok) {
      ++passed_;
      if (verbose_) cortexm::console().text("ok   ").text(what).endl();
    } else {
      ++failed_;
      cortexm::console().text("FAIL ").text(what).endl();
    }
    return ok;
  }

  std::uint32_t passed() const noexcept { return passed_; }
  std::uint32_t failed() const noexcept { return failed_; }

  int summary() const noexcept {
    cortexm::console().udec(passed_).text(" passed, ").udec(failed_).text(" failed").endl();
    return failed_ > 0x7FFFFFFFu ? 0x7FFFFFFF : static_cast<int>(failed_);
  }

 private:
  bool verbose_;
  std::uint32_t passed_ = 0;
  std::uint32_t failed_ = 0;
};

}  // namespace pvg::image_test
