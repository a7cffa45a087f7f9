// Valid images built in code, core only (no URDF, no JSON), for the format, slot and fuzz
// tests: a panda-like chain, default controller parameters and guides whose Gaussians
// are well conditioned. Each image keeps its records so a test can alter one field and
// re-encode, getting a correctly hashed image that differs only there.
#pragma once

#include <array>
#include <cstdint>
#include <string>
#include <vector>

#include "pvg/image/encode.hpp"
#include "pvg/image/format.hpp"
#include "pvg/image/model.hpp"

namespace pvg::test {

struct SyntheticSpec {
  int guides = 2;
  int gaussians = 3;  // per guide
  int dof = 7;
  std::uint32_t sequence = 1;
  std::uint64_t created_unix_s = 1700000000;
  float offset_m = 0.0f;  // shifts every guide's path, so images with equal counts differ
};

struct SyntheticImage {
  // Signed (format 3): the signature section laid out for `signer`, the signature zero
  // (encode() gives an image still to be signed: image::sign_image).
  bool signed_image = false;
  std::uint32_t security_version = 0;
  std::array<std::uint8_t, 32> signer{};
  std::uint32_t flags = 0;
  std::uint32_t sequence = 0;
  std::uint64_t created_unix_s = 0;
  image::ChainHead chain_head{};
  std::vector<image::Joint> joints;
  image::Params params{};
  std::vector<image::GuideHead> heads;
  std::vector<std::vector<image::Gaussian>> gaussians;  // per guide
  std::vector<std::uint8_t> fixed_form;  // the fixed-point form's bytes (add_fixed_form); empty: none

  std::vector<std::uint8_t> encode() const;
};

SyntheticImage make_synthetic(const SyntheticSpec& spec = {});

// Sets a guide's name (and its length) in a head record.
void set_name(image::GuideHead& head, const std::string& name);

// The records of a loaded model: encode() of the result gives the image back.
SyntheticImage records_of(const image::ImageModel<DefaultLimits>& model);

// Sets img.fixed_form to the form `pvg pack --fixed-form` makes of its records (left
// empty when the content does not convert).
void add_fixed_form(SyntheticImage& img);

// Recomputes the trailer after bytes were changed by hand.
void reseal(std::vector<std::uint8_t>& image);

}  // namespace pvg::test
