// What the board trusts, as the image validator applies it: the board's key area
// (keys/key_area.hpp) and its security counter (security/monotonic_counter.hpp). The
// default policy is a board without either, where images are judged as before signatures
// existed. docs/image-format.md, "Signed images" and "Anti-rollback".
#pragma once

#include <cstdint>

#include "pvg/keys/key_area.hpp"

namespace pvg::image {

struct ImagePolicy {
  // The board's key area; null is a board without one (as a blank area): unsigned images
  // pass, a signed one must be self-consistent (its signature verifies under the key it
  // carries). With a key provisioned, an image must be signed by a provisioned key.
  const keys::TrustedKeys* keys = nullptr;
  // The board's security counter: an image with a smaller security version is refused
  // (a version-2 image's is 0).
  std::uint32_t min_security_version = 0;
  // A board built without the float-to-fixed loader (an FPU-less one, kFixedFormOnly in
  // image/index.hpp) needs the image's fixed-point form: an image without it is refused
  // (Reason::fixed_form_missing), so that boot keeps the previous image.
  bool require_fixed_form = false;

  constexpr bool require_signature() const noexcept { return keys != nullptr && keys->require_signature(); }
};

}  // namespace pvg::image
