// The seam between the app and whatever gives it its model. At boot the app asks a
// ModelSource to configure its GuideEngine (controller parameters, chain, guides);
// on a board that is "load the newest valid image from the flash slots", in tests it
// can be a model built directly. The source reports success or a numbered reason that
// the app logs and keeps (the numbering is the source's own).
#pragma once

#include <concepts>
#include <cstdint>

#include "pvg/guide/engine.hpp"

namespace pvg::app {

struct BootResult {
  bool ok = false;
  std::uint16_t code = 0;       // the source's own status value (0 when ok)
  const char* reason = "";      // static text naming the problem
};

template <typename T, typename Engine>
concept EngineLoader = requires(T& loader, Engine& engine) {
  { loader.load(engine) } noexcept -> std::same_as<BootResult>;
};

// A non-owning reference to any EngineLoader for this engine type.
template <typename Engine>
class ModelSource {
 public:
  template <EngineLoader<Engine> T>
    requires(!std::same_as<T, ModelSource>)
  explicit ModelSource(T& loader) noexcept
      : self_(&loader), load_([](void* s, Engine& e) noexcept { return static_cast<T*>(s)->load(e); }) {}
  BootResult load(Engine& engine) noexcept { return load_(self_, engine); }

 private:
  void* self_;
  BootResult (*load_)(void*, Engine&) noexcept;
};

}  // namespace pvg::app
