// RAM per guide, per Gaussian and per joint of this board's engine, measured: sizeof of
// the engine, of an image's index (image::ImageIndex: what ImageBoot loads and the update
// session's commit loads into it; the Gaussians stay in flash) and of an image's whole
// float model (image::ImageModel: what the host tools load) at the build's limits and at
// one more guide, Gaussian or joint, so a user can pick limits for a part (docs/timing.md, "RAM per guide,
// Gaussian and joint"); and the app's parts at the build's limits.
#pragma once

#include <cstddef>

#include "pvg/app/controller_app.hpp"
#include "pvg/app/image_boot.hpp"
#include "pvg/app/update_session.hpp"
#include "pvg/cortexm/console.hpp"
#include "pvg/image/index.hpp"
#include "pvg/image/model.hpp"
#include "test_content.hpp"

namespace pvg::image_test {

template <int G, int E, int D>
struct RamAt {
  using L = Limits<G, E, D>;
  static constexpr std::size_t engine = sizeof(GuideEngine<Engine::Scalar, L>);
  static constexpr std::size_t index = sizeof(image::ImageIndex<L>);
  static constexpr std::size_t model = sizeof(image::ImageModel<L>);
};

inline void print_ram_table(cortexm::Console& c) noexcept {
  constexpr int G = Engine::kMaxGuides, E = Engine::kMaxGaussians, D = Engine::kMaxDof;
  using At = RamAt<G, E, D>;
  using MoreGuides = RamAt<G + 1, E, D>;
  using MoreGaussians = RamAt<G, E + 1, D>;
  using MoreJoints = RamAt<G, E, D + 1>;
  const auto row = [&c](const char* what, std::size_t at, std::size_t guide, std::size_t gaussians,
                        std::size_t joint) {
    // One more Gaussian per guide adds G of them: the cost of one is that over G.
    c.text("ram ").text(what).text(": ").udec(at).text(" B at the limits; +").udec(guide - at)
        .text(" B per guide, +").udec((gaussians - at) / static_cast<std::size_t>(G))
        .text(" B per Gaussian (").udec(gaussians - at).text(" B per Gaussian of every guide), +")
        .udec(joint - at).text(" B per joint").endl();
  };
  c.text("ram limits ").dec(G).text("x").dec(E).text("x").dec(D).text(" (guides x Gaussians x joints)").endl();
  row(kEngineName, At::engine, MoreGuides::engine, MoreGaussians::engine, MoreJoints::engine);
  row("image::ImageIndex (the board's)", At::index, MoreGuides::index, MoreGaussians::index, MoreJoints::index);
  row("image::ImageModel (float, the host's)", At::model, MoreGuides::model, MoreGaussians::model, MoreJoints::model);
  // The app's parts at the build's limits: ImageBoot's model storage is an image's index
  // (no Gaussians: the engine holds the board's one copy of the guides); the update
  // session's commit loads into it.
  c.text("ram app::ControllerApp ").udec(sizeof(app::ControllerApp<Engine::Scalar>)).text(" B (its engine ")
      .udec(sizeof(Engine)).text(" B), app::ImageBoot ").udec(sizeof(app::ImageBoot<Engine::Scalar>))
      .text(" B (the board's one image::ImageIndex, ").udec(At::index)
      .text(" B), app::UpdateSession ").udec(sizeof(app::UpdateSession)).text(" B (none: its commit reuses ImageBoot's)")
      .endl();
}

}  // namespace pvg::image_test
