// What a validated image loads into on the host: the whole model. It holds the chain,
// the controller parameters and the guides (with their ids, names and Gaussians), sized
// by the compile-time Limits, and configures a GuideEngine from them. A board keeps less
// (image/index.hpp: the Gaussians stay in the image's flash slot).
#pragma once

#include <array>
#include <cstdint>
#include <type_traits>

#include "pvg/robot/drive_spec.hpp"
#include "pvg/robot/joint_limits.hpp"
#include "pvg/fixed/engine.hpp"
#include "pvg/fixed/load.hpp"
#include "pvg/guide/engine.hpp"
#include "pvg/image/format.hpp"

namespace pvg::image {

// Sets `engine`'s robot, parameters and guides from an image's parameters and chain and
// its `guide_count` guides, guide n's float model being `*guide_at(n)` (nullptr when it
// cannot be had: Status::model_unreadable). Any scalar: float is copied as is (compiled
// into the engine's table); others are converted once, here. The fixed-point scalar goes
// through its loader (pvg/fixed/load.hpp, in double: soft double on an FPU-less part, at
// boot only); a refusal there is Status::non_finite_value or Status::invalid_parameter (a
// value outside the fixed-point ranges, docs/fixed-point.md).
template <typename S, typename L, typename GuideAt>
Status configure_engine(GuideEngine<S, L>& engine, const ControllerParams<float>& params,
                        const ChainModel<float, L::kMaxDof>& chain, int guide_count, GuideAt&& guide_at) noexcept {
  if constexpr (std::is_same_v<S, fixed::Scalar>) {
    const auto load_status = [](fixed::LoadError e) noexcept {
      if (e == fixed::LoadError::ok) return Status::ok;
      return e == fixed::LoadError::non_finite ? Status::non_finite_value : Status::invalid_parameter;
    };
    const ControllerParams<double> pd = convert_params<double>(params);
    fixed::Params p;
    if (const Status s = load_status(fixed::to_fixed_params(pd, p)); s != Status::ok) return s;
    fixed::Chain<L::kMaxDof> c;
    if (const Status s = load_status(fixed::to_fixed_chain(convert_chain<double>(chain), c)); s != Status::ok) return s;
    if (const Status s = engine.configure(p, c); s != Status::ok) return s;
    engine.clear_guides();
    for (int n = 0; n < guide_count; ++n) {
      const GmrModel<float, L::kMaxGaussians>* g = guide_at(n);
      if (g == nullptr) return Status::model_unreadable;
      fixed::GuideModel<L::kMaxGaussians> m;
      const Status s = load_status(fixed::to_fixed_model(convert_model<double>(*g), pd.cov_floor_m2, m));
      if (s != Status::ok) return s;
      if (const Status a = engine.add_guide(m); a != Status::ok) return a;
    }
    return Status::ok;
  } else {
    Status s;
    if constexpr (std::is_same_v<S, float>) {
      s = engine.configure(params, chain);
    } else {
      s = engine.configure(convert_params<S>(params), convert_chain<S>(chain));
    }
    if (s != Status::ok) return s;
    engine.clear_guides();
    for (int n = 0; n < guide_count; ++n) {
      const GmrModel<float, L::kMaxGaussians>* g = guide_at(n);
      if (g == nullptr) return Status::model_unreadable;
      if constexpr (std::is_same_v<S, float>) {
        s = engine.add_guide(*g);
      } else {
        s = engine.add_guide(convert_model<S>(*g));
      }
      if (s != Status::ok) return s;
    }
    return Status::ok;
  }
}

// What every loaded form of an image holds besides its guides (ImageModel here, the
// board's ImageIndex in index.hpp): the header, the robot and the controller parameters.
template <typename L>
struct ImageSetup {
  Header header{};  // as stored: sequence, creation time, counts, sections
  ChainModel<float, L::kMaxDof> chain{};
  JointLimits<L::kMaxDof> joint_limits{};
  DriveSpecs<L::kMaxDof> drives{};
  ControllerParams<float> params{};
  int guide_count = 0;
};

// Index of the guide of `image` with this id, or −1.
template <typename Image>
int find_guide_by_id(const Image& image, std::uint16_t id) noexcept {
  for (int n = 0; n < image.guide_count; ++n) {
    if (image.guides[static_cast<std::size_t>(n)].id == id) return n;
  }
  return -1;
}

template <typename L = DefaultLimits>
struct ImageModel : ImageSetup<L> {
  struct Guide {
    std::uint16_t id = 0;
    std::array<char, kNameBytes + 1> name{};  // zero terminated
    GmrModel<float, L::kMaxGaussians> gmr{};
  };

  std::array<Guide, L::kMaxGuides> guides{};

  int find_guide(std::uint16_t id) const noexcept { return find_guide_by_id(*this, id); }

  // Sets the engine's robot, parameters and guides (engine guide n = guides[n]); see
  // configure_engine above.
  template <typename S>
  Status configure(GuideEngine<S, L>& engine) const noexcept {
    return configure_engine(engine, this->params, this->chain, this->guide_count,
                            [this](int n) noexcept { return &guides[static_cast<std::size_t>(n)].gmr; });
  }
};

// Compiled once, in core/src/instances.
extern template Status ImageModel<DefaultLimits>::configure<float>(GuideEngine<float, DefaultLimits>&) const noexcept;
extern template Status ImageModel<DefaultLimits>::configure<fixed::Scalar>(GuideEngine<fixed::Scalar, DefaultLimits>&)
    const noexcept;

}  // namespace pvg::image
