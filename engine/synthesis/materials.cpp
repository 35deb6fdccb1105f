#include "engine/synthesis/materials.h"

#include <stdexcept>

#include "engine/pptbf/field_renderer.h"
#include "engine/pptbf/transition.h"
#include "engine/pptbf/transition_pass.h"

namespace spt::synthesis {

std::vector<uint8_t> materialMask(vk::Context& ctx, const Recipe& r) {
  if (!r.hasTransition()) throw std::invalid_argument("materialMask: the recipe has no transition map");
  const pptbf::TransitionMap map = pptbf::transitionFromText(r.transition);
  // The finest level's window (ProceduralGuidance::levelWindow(0, …)): output pixel x at x·s.
  const pptbf::Window w{double(r.originX) * r.scale, double(r.originY) * r.scale, r.scale, r.width, r.height};
  const std::vector<float> t = pptbf::transitionField(map, w);
  std::vector<float> label;
  if (!r.toSource.empty()) {
    pptbf::TransitionPass pass(ctx, w.width, w.height);
    pass.setParams(r.params, r.to);
    label = pptbf::TransitionRenderer(ctx).render(pass, w, t, true).label;
  } else {
    label = pptbf::FieldRenderer(ctx).render(r.params, w, true).label;
  }
  std::vector<uint8_t> m(t.size());
  for (size_t k = 0; k < t.size(); ++k) m[k] = label[k] < t[k] ? 1 : 0;
  return m;
}

void compositeMaterials(SessionTile& a, const SessionTile& b, const std::vector<uint8_t>& mask, const Recipe& r) {
  const Rect& t = a.rect;
  for (int y = 0; y < t.h; ++y)
    for (int x = 0; x < t.w; ++x) {
      const size_t k = size_t(y) * t.w + x;
      if (!mask[size_t(t.y0 - r.originY + y) * size_t(r.width) + size_t(t.x0 - r.originX + x)]) continue;
      a.result.coords[k] = b.result.coords[k];
      a.result.maps[0][k] = b.result.maps[0][k];
    }
}

}  // namespace spt::synthesis
