// What a validated image loads into: the firmware's static runtime model. It holds the
// chain, the controller parameters and the guides (with their ids and names), sized by
// the compile-time Limits, and configures a GuideEngine from them.
#pragma once

#include <array>
#include <cstdint>

#include "pvg/guide/engine.hpp"
#include "pvg/image/format.hpp"

namespace pvg::image {

template <typename L = DefaultLimits>
struct ImageModel {
  struct Guide {
    std::uint16_t id = 0;
    std::array<char, kNameBytes + 1> name{};  // zero terminated
    GmrModel<float, L::kMaxGaussians> gmr{};
  };

  Header header{};  // as stored: sequence, creation time, counts, sections
  ChainModel<float, L::kMaxDof> chain{};
  ControllerParams<float> params{};
  std::array<Guide, L::kMaxGuides> guides{};
  int guide_count = 0;

  // Index of the guide with this id, or −1.
  int find_guide(std::uint16_t id) const noexcept {
    for (int n = 0; n < guide_count; ++n) {
      if (guides[static_cast<std::size_t>(n)].id == id) return n;
    }
    return -1;
  }

  // Sets the engine's robot, parameters and guides (engine guide n = guides[n]).
  // Any scalar: float is copied as is; others are converted once, here.
  template <typename S>
  Status configure(GuideEngine<S, L>& engine) const noexcept {
    Status s;
    if constexpr (std::is_same_v<S, float>) {
      s = engine.configure(params, chain);
    } else {
      s = engine.configure(convert_params<S>(params), convert_chain<S>(chain));
    }
    if (s != Status::ok) return s;
    engine.clear_guides();
    for (int n = 0; n < guide_count; ++n) {
      const auto& g = guides[static_cast<std::size_t>(n)].gmr;
      if constexpr (std::is_same_v<S, float>) {
        s = engine.add_guide(g);
      } else {
        s = engine.add_guide(convert_model<S>(g));
      }
      if (s != Status::ok) return s;
    }
    return Status::ok;
  }
};

}  // namespace pvg::image
