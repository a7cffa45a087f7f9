// What a board keeps of a validated image: everything but the Gaussians. The header, the
// chain with its joint limits and drives, the controller parameters, and per guide its id,
// its Gaussian count and where its record is in the image. The Gaussians stay in the
// image's bytes (its flash slot) and are read back one guide at a time (read_guide) when
// the engine takes them: at boot (configure) and in a hot swap. So a board holds one copy
// of its guides, the engine's, and an index of ≈ 1.1 KB beside it instead of a second
// model (image::ImageModel, 11 KB at the default limits: what the host tools load).
//
// Reading back trusts the bytes because the validator passed them moments before: the
// caller reads from the slot it validated, which nothing writes until an update's begin
// erases it (and a running image's slot is never an update's). Each guide's head is read
// again and must name the same id and count, so a slot that changed anyway is refused
// (Status::model_unreadable), and the engine checks every value it takes (check_model).
#pragma once

#include <array>
#include <cstdint>
#include <span>

#include "pvg/image/convert.hpp"
#include "pvg/image/format.hpp"
#include "pvg/image/model.hpp"
#include "pvg/image/source.hpp"

namespace pvg::image {

template <typename L = DefaultLimits>
struct ImageIndex : ImageSetup<L> {
  struct Guide {
    std::uint16_t id = 0;
    std::uint8_t gaussian_count = 0;
    std::uint32_t record_offset = 0;  // its GuideHead's offset in the image [bytes]
  };

  std::array<Guide, L::kMaxGuides> guides{};

  int find_guide(std::uint16_t id) const noexcept { return find_guide_by_id(*this, id); }

  // As ImageModel::configure, guide n's Gaussians read from `image` (the bytes this index
  // was validated from) into one guide's scratch model on the stack (≈ 1.2 KB).
  template <typename S, ByteSource Src>
  Status configure(GuideEngine<S, L>& engine, const Src& image) const noexcept;
};

// Guide n's model, read back from `image` (the bytes `index` was validated from): false
// when a read fails or its head no longer names the same id and Gaussian count.
template <typename L, ByteSource Src>
bool read_guide(const Src& image, const ImageIndex<L>& index, int n, GmrModel<float, L::kMaxGaussians>& out) noexcept {
  if (n < 0 || n >= index.guide_count) return false;
  const typename ImageIndex<L>::Guide& g = index.guides[static_cast<std::size_t>(n)];
  if (g.gaussian_count == 0 || g.gaussian_count > L::kMaxGaussians) return false;
  std::array<std::uint8_t, kGaussianBytes> buf{};  // the larger of the two records
  static_assert(kGaussianBytes >= kGuideHeadBytes);
  GuideHead head;
  if (!image.read(g.record_offset, std::span<std::uint8_t>(buf.data(), kGuideHeadBytes))) return false;
  wire::decode(std::span<const std::uint8_t>(buf.data(), kGuideHeadBytes), head);
  if (head.id != g.id || head.gaussian_count != g.gaussian_count) return false;
  for (int e = 0; e < g.gaussian_count; ++e) {
    const auto at = static_cast<std::uint32_t>(g.record_offset + kGuideHeadBytes + static_cast<std::size_t>(e) * kGaussianBytes);
    if (!image.read(at, std::span<std::uint8_t>(buf))) return false;
    Gaussian rec;
    wire::RawReader reader(buf.data());  // buf holds exactly one record: no bounds to check
    reader(rec);
    out.components[static_cast<std::size_t>(e)] = gaussian_from_record(rec);
  }
  out.count = g.gaussian_count;
  return true;
}

template <typename L>
template <typename S, ByteSource Src>
Status ImageIndex<L>::configure(GuideEngine<S, L>& engine, const Src& image) const noexcept {
  GmrModel<float, L::kMaxGaussians> scratch;
  return configure_engine(engine, this->params, this->chain, this->guide_count,
                          [&](int n) noexcept -> const GmrModel<float, L::kMaxGaussians>* {
                            return read_guide(image, *this, n, scratch) ? &scratch : nullptr;
                          });
}

}  // namespace pvg::image
