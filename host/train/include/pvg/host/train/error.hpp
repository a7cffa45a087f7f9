// The one error type of training. Host code, so failures are exceptions; the message
// always names the place (file and line, column, option or cluster) and the problem,
// and nothing is written once one is thrown.
#pragma once

#include <stdexcept>
#include <string>

namespace pvg::host::train {

class TrainError : public std::runtime_error {
 public:
  explicit TrainError(const std::string& message) : std::runtime_error(message) {}
};

}  // namespace pvg::host::train
