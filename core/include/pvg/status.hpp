// Errors of the core's set-up calls. The tick itself cannot fail: it degrades
// (see safety/faults.hpp) and says so in its output.
#pragma once

#include <cstdint>

namespace pvg {

enum class Status : std::uint8_t {
  ok = 0,
  too_many_guides,     // more guides than Limits::kMaxGuides
  too_many_gaussians,  // a guide with more Gaussians than Limits::kMaxGaussians
  empty_guide,         // a guide with no Gaussians
  too_many_joints,     // a chain with more joints than Limits::kMaxDof
  no_joints,           // a chain with no joints
  non_finite_value,    // a NaN or infinity in a model or parameter
  invalid_parameter,   // a parameter outside its documented range (see ControllerParams)
  bad_guide_index,     // a guide index not below the number of loaded guides
  model_unreadable,    // a validated model's bytes did not read back the same from their
                       // source (I/O error, or the flash changed since it was validated)
};

constexpr const char* to_string(Status s) noexcept {
  switch (s) {
    case Status::ok: return "ok";
    case Status::too_many_guides: return "more guides than the core's limit";
    case Status::too_many_gaussians: return "more Gaussians in a guide than the core's limit";
    case Status::empty_guide: return "a guide has no Gaussians";
    case Status::too_many_joints: return "more joints than the core's limit";
    case Status::no_joints: return "the robot chain has no joints";
    case Status::non_finite_value: return "a value is NaN or infinite";
    case Status::invalid_parameter: return "a parameter is outside its documented range";
    case Status::bad_guide_index: return "no guide with that index";
    case Status::model_unreadable: return "the model's bytes did not read back from their source";
  }
  return "unknown status";
}

}  // namespace pvg
