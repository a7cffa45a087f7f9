// The packing side of the fixed-point form (fixed_form.hpp): a loaded image's parameters,
// chain and guides converted by the loader a board without the form runs (fixed/load.hpp,
// in double), so that the words are exactly what such a board computed at boot. For the
// host (`pvg pack --fixed-form`) and tests; a board only reads the form.
#pragma once

#include <array>
#include <cstddef>
#include <cstdint>
#include <span>

#include "pvg/fixed/load.hpp"
#include "pvg/image/fixed_form.hpp"
#include "pvg/image/model.hpp"

namespace pvg::image {

struct FixedFormResult {
  fixed::LoadError error = fixed::LoadError::ok;
  int guide = -1;        // the guide refused (image order); −1: the parameters or the chain
  bool chain = false;    // the chain was refused (else, with guide −1, the parameters)
  std::size_t size = 0;  // bytes written (0 on a refusal or when `out` is too small)
  bool ok() const noexcept { return error == fixed::LoadError::ok && size > 0; }
};

template <typename L>
FixedFormResult make_fixed_form(const ImageModel<L>& model, std::span<std::uint8_t> out) noexcept {
  FixedFormResult r;
  const ControllerParams<double> pd = convert_params<double>(model.params);
  fixed::Params params;
  if ((r.error = fixed::to_fixed_params(pd, params)) != fixed::LoadError::ok) return r;
  fixed::Chain<L::kMaxDof> chain;
  if ((r.error = fixed::to_fixed_chain(convert_chain<double>(model.chain), chain)) != fixed::LoadError::ok) {
    r.chain = true;
    return r;
  }
  std::array<fixed::GuideModel<L::kMaxGaussians>, L::kMaxGuides> guides{};
  std::array<std::uint16_t, L::kMaxGuides> ids{};
  for (int n = 0; n < model.guide_count; ++n) {
    const auto k = static_cast<std::size_t>(n);
    r.error = fixed::to_fixed_model(convert_model<double>(model.guides[k].gmr), pd.cov_floor_m2, guides[k]);
    if (r.error != fixed::LoadError::ok) {
      r.guide = n;
      return r;
    }
    ids[k] = model.guides[k].id;
  }
  const auto count = static_cast<std::size_t>(model.guide_count);
  r.size = encode_fixed_form<L::kMaxDof, L::kMaxGaussians>(
      params, chain, std::span<const fixed::GuideModel<L::kMaxGaussians>>(guides.data(), count),
      std::span<const std::uint16_t>(ids.data(), count), out);
  return r;
}

}  // namespace pvg::image
