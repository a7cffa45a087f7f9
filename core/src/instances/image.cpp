// The image validator, loader and slots for the default limits (scalar-independent:
// images store binary32), so the library carries them for every board.
#include "pvg/image/slots.hpp"
#include "pvg/image/validate.hpp"

namespace pvg::image {
template ImageCheck check_image<DefaultLimits, SpanSource>(const SpanSource&, LengthRule, const ImagePolicy&) noexcept;
template ImageCheck load_image<DefaultLimits, SpanSource>(const SpanSource&, ImageModel<DefaultLimits>&, LengthRule,
                                                          const ImagePolicy&) noexcept;
template class ImageSlots<DefaultLimits>;
}  // namespace pvg::image
