#include "pvg/canlog/checker.hpp"

#include <algorithm>
#include <map>
#include <utility>

namespace pvg::canlog {

namespace {

// A rule reports its first few breaks line by line and the rest as one count, so a
// log of thousands of bad cycles stays readable.
constexpr std::size_t kFindingsPerRule = 10;

class Reporter {
 public:
  Reporter(std::string rule, std::vector<Finding>& out) : rule_(std::move(rule)), out_(out) {}
  Reporter(const Reporter&) = delete;
  Reporter& operator=(const Reporter&) = delete;
  ~Reporter() {
    if (count_ > kFindingsPerRule) {
      out_.push_back({0, rule_, std::to_string(count_ - kFindingsPerRule) + " more like the above"});
    }
  }
  void add(std::size_t line, std::string message) {
    if (++count_ <= kFindingsPerRule) out_.push_back({line, rule_, std::move(message)});
  }

 private:
  std::string rule_;
  std::vector<Finding>& out_;
  std::size_t count_ = 0;
};

bool is(const Classified& c, const std::string& kind) { return c.kind && c.kind->name == kind; }

std::string us(std::int64_t v) { return std::to_string(v) + " µs"; }

}  // namespace

std::string to_string(const Finding& finding, std::string_view source) {
  std::string out(source);
  if (finding.line != 0) {
    out += ':';
    out += std::to_string(finding.line);
  }
  out += ": [";
  out += finding.rule;
  out += "] ";
  out += finding.message;
  return out;
}

Checker& Checker::all_defined() {
  rules_.push_back([](const std::vector<Classified>& log, std::vector<Finding>& out) {
    Reporter r("defined", out);
    for (const Classified& c : log) {
      if (!c.kind) r.add(c.record->line, "frame " + format_frame(c.record->frame) + " is not defined by the protocol");
    }
  });
  return *this;
}

Checker& Checker::period(std::string kind, PeriodRule rule) {
  rules_.push_back([=](const std::vector<Classified>& log, std::vector<Finding>& out) {
    const std::string name = "period " + kind;
    std::vector<Finding> off;  // reported only when there are more than allowed
    std::vector<std::int64_t> gaps;
    const Record* previous = nullptr;
    std::size_t seen = 0;
    for (const Classified& c : log) {
      if (!is(c, kind)) continue;
      ++seen;
      if (previous) {
        std::int64_t gap = c.record->time_us - previous->time_us;
        gaps.push_back(gap);
        if (gap < rule.nominal_us - rule.tolerance_us || gap > rule.nominal_us + rule.tolerance_us) {
          off.push_back({c.record->line, name,
                         us(gap) + " after the previous " + kind + " (line " + std::to_string(previous->line) +
                             "); expected " + us(rule.nominal_us) + " ± " + us(rule.tolerance_us)});
        }
      }
      previous = c.record;
    }
    Reporter r(name, out);
    if (seen < rule.min_count) {
      r.add(0, std::to_string(seen) + " " + kind + " frames; at least " + std::to_string(rule.min_count) + " expected");
    }
    if (gaps.empty()) return;
    auto allowed = static_cast<std::size_t>(rule.max_off_fraction * static_cast<double>(gaps.size()));
    if (off.size() > allowed) {
      for (Finding& f : off) r.add(f.line, std::move(f.message));
      r.add(0, std::to_string(off.size()) + " of " + std::to_string(gaps.size()) + " gaps off time; at most " +
                   std::to_string(allowed) + " allowed");
    }
    std::nth_element(gaps.begin(), gaps.begin() + static_cast<std::ptrdiff_t>(gaps.size() / 2), gaps.end());
    std::int64_t median = gaps[gaps.size() / 2];
    if (median < rule.nominal_us - rule.tolerance_us || median > rule.nominal_us + rule.tolerance_us) {
      r.add(0, "median gap " + us(median) + "; expected " + us(rule.nominal_us) + " ± " + us(rule.tolerance_us));
    }
  });
  return *this;
}

Checker& Checker::per_cycle(std::string cycle_kind, std::string kind, std::set<unsigned> nodes, unsigned per_cycle,
                            std::size_t min_cycles) {
  rules_.push_back([=](const std::vector<Classified>& log, std::vector<Finding>& out) {
    Reporter r(kind + " per " + cycle_kind, out);
    std::map<unsigned, unsigned> counts;
    const Record* cycle_start = nullptr;
    bool started = false;  // the first `kind` frame has been seen
    std::size_t cycles = 0;
    auto close_cycle = [&](const Record& next) {
      ++cycles;
      for (unsigned node : nodes) {
        unsigned n = counts[node];
        if (n != per_cycle) {
          r.add(next.line, "node " + std::to_string(node) + " sent " + std::to_string(n) + " " + kind +
                               " in the cycle from line " + std::to_string(cycle_start->line) + "; expected " +
                               std::to_string(per_cycle));
        }
      }
    };
    for (const Classified& c : log) {
      if (is(c, cycle_kind)) {
        if (cycle_start && started) close_cycle(*c.record);
        cycle_start = c.record;
        counts.clear();
      } else if (is(c, kind)) {
        if (!started && cycle_start) started = true;
        if (!nodes.count(c.kind->node)) {
          r.add(c.record->line, kind + " from node " + std::to_string(c.kind->node) + ", which is not one of the expected nodes");
        }
        ++counts[c.kind->node];
      }
    }
    if (cycles < min_cycles) {
      r.add(0, std::to_string(cycles) + " complete " + cycle_kind + " cycles carrying " + kind + "; at least " +
                   std::to_string(min_cycles) + " expected");
    }
  });
  return *this;
}

Checker& Checker::first_in_order(std::vector<std::string> kinds) {
  rules_.push_back([=](const std::vector<Classified>& log, std::vector<Finding>& out) {
    Reporter r("start-up order", out);
    std::vector<const Record*> first(kinds.size(), nullptr);
    for (const Classified& c : log) {
      for (std::size_t k = 0; k < kinds.size(); ++k) {
        if (!first[k] && is(c, kinds[k])) first[k] = c.record;
      }
    }
    const Record* previous = nullptr;
    for (std::size_t k = 0; k < kinds.size(); ++k) {
      if (!first[k]) {
        r.add(0, "no " + kinds[k] + " frame at all");
        continue;
      }
      if (previous && first[k]->line < previous->line) {
        r.add(first[k]->line, "first " + kinds[k] + " comes before the first " + kinds[k - 1] + " (line " +
                                  std::to_string(previous->line) + ")");
      }
      previous = first[k];
    }
  });
  return *this;
}

Checker& Checker::answered(std::string request, std::string response, std::int64_t timeout_us) {
  rules_.push_back([=](const std::vector<Classified>& log, std::vector<Finding>& out) {
    Reporter r(response + " answers " + request, out);
    std::map<unsigned, const Record*> open;  // node → its unanswered request
    for (const Classified& c : log) {
      if (is(c, request)) {
        auto it = open.find(c.kind->node);
        if (it != open.end() && it->second) {
          r.add(it->second->line, request + " to node " + std::to_string(c.kind->node) +
                                      " not answered before the next request (line " + std::to_string(c.record->line) + ")");
        }
        open[c.kind->node] = c.record;
      } else if (is(c, response)) {
        auto it = open.find(c.kind->node);
        if (it == open.end() || !it->second) {
          r.add(c.record->line, response + " from node " + std::to_string(c.kind->node) + " answers no request");
          continue;
        }
        std::int64_t delay = c.record->time_us - it->second->time_us;
        if (delay > timeout_us) {
          r.add(c.record->line, response + " from node " + std::to_string(c.kind->node) + " came " + us(delay) +
                                    " after its request (line " + std::to_string(it->second->line) + "); allowed " +
                                    us(timeout_us));
        }
        it->second = nullptr;
      }
    }
    for (const auto& [node, req] : open) {
      if (req) r.add(req->line, request + " to node " + std::to_string(node) + " never answered");
    }
  });
  return *this;
}

Checker& Checker::count(std::string kind, std::size_t min, std::size_t max) {
  rules_.push_back([=](const std::vector<Classified>& log, std::vector<Finding>& out) {
    Reporter r("count " + kind, out);
    std::size_t n = static_cast<std::size_t>(std::count_if(log.begin(), log.end(), [&](const Classified& c) { return is(c, kind); }));
    if (n < min || n > max) {
      r.add(0, std::to_string(n) + " " + kind + " frames; expected " + std::to_string(min) + " .. " + std::to_string(max));
    }
  });
  return *this;
}

Checker& Checker::exactly(std::vector<Frame> expected) {
  rules_.push_back([expected = std::move(expected)](const std::vector<Classified>& log, std::vector<Finding>& out) {
    Reporter r("exact frames", out);
    std::size_t n = std::min(log.size(), expected.size());
    for (std::size_t i = 0; i < n; ++i) {
      if (!(log[i].record->frame == expected[i])) {
        r.add(log[i].record->line, "frame " + std::to_string(i + 1) + " is " + format_frame(log[i].record->frame) +
                                       "; expected " + format_frame(expected[i]));
      }
    }
    if (log.size() > expected.size()) {
      r.add(log[n].record->line, "unexpected frame " + format_frame(log[n].record->frame) + " after the " +
                                     std::to_string(expected.size()) + " expected ones");
    } else if (log.size() < expected.size()) {
      r.add(0, "log ends after " + std::to_string(log.size()) + " frames; " + std::to_string(expected.size()) +
                   " expected, next " + format_frame(expected[n]));
    }
  });
  return *this;
}

Checker& Checker::rule(std::string name, std::function<void(const std::vector<Classified>&, const Report&)> body) {
  rules_.push_back([name = std::move(name), body = std::move(body)](const std::vector<Classified>& log,
                                                                    std::vector<Finding>& out) {
    Reporter r(name, out);
    body(log, [&r](std::size_t line, std::string message) { r.add(line, std::move(message)); });
  });
  return *this;
}

std::vector<Finding> Checker::check(const std::vector<Record>& log) const {
  std::vector<Classified> classified;
  classified.reserve(log.size());
  for (const Record& record : log) classified.push_back({&record, classifier_(record.frame)});
  std::vector<Finding> findings;
  for (const Rule& rule : rules_) rule(classified, findings);
  return findings;
}

}  // namespace pvg::canlog
