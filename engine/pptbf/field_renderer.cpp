#include "engine/pptbf/field_renderer.h"

#include <stdexcept>

namespace spt::pptbf {
struct FieldRenderer::Impl {};
FieldRenderer::FieldRenderer(vk::Context& ctx) : ctx_(ctx), impl_(nullptr) {}
FieldRenderer::~FieldRenderer() = default;
FieldImage FieldRenderer::render(const Params&, const Window&, bool, const Progress&) {
  throw std::logic_error("FieldRenderer: GPU PPTBF pass not wired yet");
}
}  // namespace spt::pptbf
