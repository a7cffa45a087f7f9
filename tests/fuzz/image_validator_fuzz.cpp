// libFuzzer target for the firmware image validator (core/include/pvg/image/validate.hpp).
//
// Each input is judged twice: as given (framing and the SHA-256 get fuzzed), and with
// its total_size set to the input's length and its trailer re-hashed, so that fuzzed
// content reaches the checks behind the hash, which random bytes never would.
// Properties, each a crash (trap) when broken:
//   - no crash, leak or undefined behaviour on any input (ASan + UBSan);
//   - check_image() and load_image() agree (on the re-hashed inputs, where it matters);
//   - an accepted image configures a GuideEngine and ticks without a non-finite
//     result or a covariance fault at a few arm poses;
//   - an accepted image is canonical: its loaded model re-encodes to the same bytes (with a
//     fixed-point form: the same float sections and size);
//   - an accepted fixed-point form configures a GuideEngine<fixed::Scalar> from its words
//     and ticks without a covariance fault at the same poses.
#include <algorithm>
#include <array>
#include <cstdint>
#include <cstring>
#include <span>
#include <vector>

#include "pvg/fixed/engine.hpp"
#include "pvg/guide/engine.hpp"
#include "pvg/image/index.hpp"
#include "pvg/image/encode.hpp"
#include "pvg/image/validate.hpp"
#include "support/synthetic_image.hpp"

namespace {

using L = pvg::DefaultLimits;
constexpr std::size_t kMaxImage = pvg::image::max_image_bytes<L>();

void require(bool ok) {
  if (!ok) __builtin_trap();
}

void exercise_engine(const pvg::image::ImageModel<L>& model) {
  static pvg::GuideEngine<float, L> engine;
  require(model.configure(engine) == pvg::Status::ok);
  pvg::GuideEngine<float, L>::JointVector q = pvg::GuideEngine<float, L>::JointVector::Zero();
  pvg::GuideEngine<float, L>::JointVector qd = pvg::GuideEngine<float, L>::JointVector::Zero();
  constexpr float kPoses[3][7] = {
      {0, 0, 0, 0, 0, 0, 0}, {0.0f, -0.3f, 0.0f, -2.2f, 0.0f, 2.0f, 0.8f}, {1.0f, 0.5f, -0.7f, -1.0f, 0.4f, 1.2f, -0.3f}};
  for (const auto& pose : kPoses) {
    for (int i = 0; i < model.chain.dof; ++i) q(i) = pose[i % 7];
    const auto& out = engine.tick(q, qd);
    using pvg::TickFault;
    require(!out.faults.has(TickFault::non_finite_force) && !out.faults.has(TickFault::non_finite_torque) &&
            !out.faults.has(TickFault::covariance_not_pd));
    for (int i = 0; i < model.chain.dof; ++i) require(std::isfinite(out.torque_nm(i)));
    qd(0) = 0.5f;
  }
}

void exercise_fixed_engine(std::span<const std::uint8_t> bytes) {
  static pvg::image::ImageIndex<L> index;
  static pvg::GuideEngine<pvg::fixed::Scalar, L> engine;
  const pvg::image::SpanSource src(bytes);
  require(pvg::image::load_image<L>(src, index).ok() && index.has_fixed_form());
  require(index.configure(engine, src) == pvg::Status::ok);
  using Engine = pvg::GuideEngine<pvg::fixed::Scalar, L>;
  Engine::JointVector q = Engine::JointVector::Zero(), qd = Engine::JointVector::Zero();
  constexpr float kPoses[2][7] = {{0.0f, -0.3f, 0.0f, -2.2f, 0.0f, 2.0f, 0.8f}, {1.0f, 0.5f, -0.7f, -1.0f, 0.4f, 1.2f, -0.3f}};
  for (const auto& pose : kPoses) {
    for (int i = 0; i < index.chain.dof; ++i) q(i) = pvg::fixed::Scalar::from_float(pose[i % 7]);
    require(!engine.tick(q, qd).faults.has(pvg::TickFault::covariance_not_pd));
  }
}

void judge(std::span<const std::uint8_t> bytes, bool compare_with_check) {
  static pvg::image::ImageModel<L> model;
  const pvg::image::ImageCheck loaded = pvg::image::load_image<L>(bytes, model);
  if (compare_with_check) {
    const pvg::image::ImageCheck checked = pvg::image::check_image<L>(bytes);
    require(loaded.error.reason == checked.error.reason && loaded.error.offset == checked.error.offset);
  }
  if (!loaded.ok()) return;
  exercise_engine(model);
  // A signed image's signature is not in the model (and a fuzzer cannot forge one), so the
  // canonical re-encoding is an unsigned image's property.
  if (loaded.signed_image) return;
  pvg::test::SyntheticImage records = pvg::test::records_of(model);
  if ((loaded.header.flags & pvg::image::kFlagFixedForm) == 0) {
    const std::vector<std::uint8_t> again = records.encode();
    require(again.size() == bytes.size() && std::equal(again.begin(), again.end(), bytes.begin()));
    return;
  }
  // The float sections as they were (after the header's size and flags, up to the form).
  const pvg::image::SectionEntry& guides = loaded.header.sections[static_cast<std::size_t>(pvg::image::Section::guides)];
  const std::size_t form_at = std::size_t{guides.offset} + guides.size;
  exercise_fixed_engine(bytes);
  // (The host's loader may refuse what the validator's float slack lets by, at a bound: then
  // only the float sections compare.)
  pvg::test::add_fixed_form(records);
  const std::vector<std::uint8_t> again = records.encode();
  require(again.size() >= form_at && (again.size() == bytes.size() || records.fixed_form.empty()) &&
          std::equal(again.begin() + 16, again.begin() + static_cast<std::ptrdiff_t>(form_at), bytes.begin() + 16));
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::span<const std::uint8_t> input(data, size);
  judge(input, false);
  if (size >= pvg::image::kMinImageBytes && size <= kMaxImage) {
    static std::array<std::uint8_t, kMaxImage> buf;
    std::memcpy(buf.data(), data, size);
    const auto total = static_cast<std::uint32_t>(size);
    for (std::size_t i = 0; i < 4; ++i) buf[8 + i] = static_cast<std::uint8_t>(total >> (8 * i));
    const std::span<std::uint8_t> image(buf.data(), size);
    pvg::image::seal_image(image);
    judge(image, true);
  }
  return 0;
}
