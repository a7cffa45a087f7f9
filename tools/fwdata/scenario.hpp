// What the firmware test data generator produces, before it is written out as C++:
// content (the robot, the controller parameters and the guides, in the firmware's
// float), and scenarios (a sequence of tick inputs run against one content, with the
// outputs the host computed with the same float engine).
#pragma once

#include <array>
#include <cstdint>
#include <string>
#include <vector>

#include "pvg/guide/engine.hpp"

namespace pvg::fwdata {

using Engine = GuideEngine<float>;
constexpr int kMaxGuides = Engine::kMaxGuides;
constexpr int kMaxDof = Engine::kMaxDof;

struct Content {
  std::string name;     // C++ identifier stem, e.g. "bundled"
  std::string summary;  // one line for the generated file's comments
  Engine::Chain chain;
  Engine::Params params;
  std::vector<Engine::Source> guides;
};

enum StepFlag : std::uint8_t {
  kResetBefore = 1u << 0,      // engine.reset() before this tick
  kSetPhasesBefore = 1u << 1,  // engine.set_phase(n, phase[n]) for every guide before it
};

struct StepInput {
  std::array<float, kMaxDof> q_rad{};
  std::array<float, kMaxDof> qd_radps{};
  std::array<float, kMaxGuides> phase{};  // used with kSetPhasesBefore
  GuideMode mode = GuideMode::hard;
  std::uint8_t flags = 0;
};

struct StepExpected {
  std::array<float, kMaxDof> torque_nm{};
  std::array<float, 3> force_n{};
  std::array<float, kMaxGuides> phase{};
  std::array<float, kMaxGuides> weight{};
  std::uint16_t faults = 0;
};

// The fixed-point engine's outputs, as raw values (torque, force: Q13.18; phase, weight:
// the engine scalar Q13.18), for the Cortex-M3's self-test: compared bit for bit.
struct StepExpectedFixed {
  std::array<std::int32_t, kMaxDof> torque_raw{};
  std::array<std::int32_t, 3> force_raw{};
  std::array<std::int32_t, kMaxGuides> phase_raw{};
  std::array<std::int32_t, kMaxGuides> weight_raw{};
  std::uint16_t faults = 0;
};

struct Scenario {
  std::string name;     // C++ identifier stem
  std::string summary;  // one line
  int content = 0;      // index into the content list
  std::vector<StepInput> inputs;
  std::vector<StepExpected> expected;  // for the first expected.size() inputs
  std::vector<StepExpectedFixed> expected_fixed;  // the same steps, fixed-point engine
};

// Runs the host's float engine over the first `checked` inputs of `s` (all if −1).
std::vector<StepExpected> run_on_host(const Content& content, const std::vector<StepInput>& inputs,
                                      int checked);

// The same with the fixed-point engine, loaded the way the firmware loads it (the float
// content → double → pvg/fixed/load.hpp; inputs rounded once by Fixed::from_double).
// Empty when the fixed-point loader refuses the content.
std::vector<StepExpectedFixed> run_on_host_fixed(const Content& content, const std::vector<StepInput>& inputs,
                                                 int checked);

}  // namespace pvg::fwdata
