// Explicit instantiations of the image validator, loader and slots for the default
// limits, so the static library carries them and the Cortex-M build compiles them with
// the project's warnings.
#include "pvg/image/slots.hpp"
#include "pvg/image/validate.hpp"

namespace pvg::image {
template ImageCheck check_image<DefaultLimits, SpanSource>(const SpanSource&, LengthRule) noexcept;
template ImageCheck load_image<DefaultLimits, SpanSource>(const SpanSource&, ImageModel<DefaultLimits>&,
                                                          LengthRule) noexcept;
template Status ImageModel<DefaultLimits>::configure<float>(GuideEngine<float, DefaultLimits>&) const noexcept;
template Status ImageModel<DefaultLimits>::configure<fixed::Scalar>(GuideEngine<fixed::Scalar, DefaultLimits>&) const noexcept;
template class ImageSlots<DefaultLimits>;
}  // namespace pvg::image
