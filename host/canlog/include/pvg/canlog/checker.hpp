// Checks a recorded bus against what a protocol allows. A classifier (supplied by the
// protocol: the project's CANopen/host-link decoder, or a test's own frame set) names
// each frame's kind and node; rules then look at the classified log — every frame
// defined, a kind's period, so many frames per node per cycle, start-up order,
// requests answered — and each broken rule becomes a finding that names the log line.
#pragma once

#include <cstddef>
#include <cstdint>
#include <functional>
#include <optional>
#include <set>
#include <string>
#include <vector>

#include "pvg/canlog/parse.hpp"

namespace pvg::canlog {

// What the protocol says a frame is. `node` is 0 for frames that belong to no node
// (SYNC, NMT, host link).
struct Kind {
  std::string name;
  unsigned node = 0;
};

// nullopt: the protocol defines no such frame.
using Classifier = std::function<std::optional<Kind>(const Frame&)>;

struct Finding {
  std::size_t line = 0;  // log line of the offending frame; 0 for a finding about the whole log
  std::string rule;      // which rule
  std::string message;   // what was seen and what was expected
};

// "SOURCE:LINE: [rule] message" (no line part when line is 0).
std::string to_string(const Finding& finding, std::string_view source);

struct PeriodRule {
  std::int64_t nominal_us = 0;    // expected gap between consecutive frames [µs]
  std::int64_t tolerance_us = 0;  // a gap within nominal ± tolerance is on time [µs]
  std::size_t min_count = 2;      // frames of the kind that must be seen
  // Share of gaps allowed off time. 0 for a deterministic bus (simulated time); a VM
  // under TCG on a loaded host gets preempted now and then, which moves single frames.
  double max_off_fraction = 0;
};

struct Classified {
  const Record* record = nullptr;
  std::optional<Kind> kind;
};

class Checker {
 public:
  explicit Checker(Classifier classifier) : classifier_(std::move(classifier)) {}

  // Every frame is one the protocol defines.
  Checker& all_defined();
  // Frames of `kind` come every rule.nominal_us: the median gap and all but a share of
  // the gaps are within nominal ± tolerance (see PeriodRule).
  Checker& period(std::string kind, PeriodRule rule);
  // Between two consecutive `cycle_kind` frames, each node of `nodes` sends exactly
  // `per_cycle` frames of `kind`. Cycles before the first `kind` frame (start-up) are
  // not counted; from then on every complete cycle is, and at least `min_cycles` must be.
  Checker& per_cycle(std::string cycle_kind, std::string kind, std::set<unsigned> nodes, unsigned per_cycle,
                     std::size_t min_cycles);
  // The first frames of these kinds appear in this order (each at least once).
  Checker& first_in_order(std::vector<std::string> kinds);
  // Each `request` frame to a node is answered by a `response` frame of the same node
  // within `timeout_us` [µs], before that node's next request.
  Checker& answered(std::string request, std::string response, std::int64_t timeout_us);
  // Frames of `kind` number between min and max.
  Checker& count(std::string kind, std::size_t min, std::size_t max);
  // The log's frames are exactly `expected`, in order.
  Checker& exactly(std::vector<Frame> expected);
  // A rule of the caller's own (a protocol's counters, a test's expectations): `body`
  // looks at the classified log and calls report(line, message) for every break; the
  // findings are named `name` and capped like the built-in rules'.
  using Report = std::function<void(std::size_t line, std::string message)>;
  Checker& rule(std::string name, std::function<void(const std::vector<Classified>&, const Report&)> body);

  // Runs every rule, in the order they were added; an empty result means the log passed.
  std::vector<Finding> check(const std::vector<Record>& log) const;

 private:
  using Rule = std::function<void(const std::vector<Classified>&, std::vector<Finding>&)>;
  Classifier classifier_;
  std::vector<Rule> rules_;
};

}  // namespace pvg::canlog
