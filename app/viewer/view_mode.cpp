#include "app/viewer/view_mode.h"

#include "app/viewer/compositor.h"

namespace spt::viewer {

const char* modeName(ViewMode m) {
  switch (m) {
    case ViewMode::Field: return "field";
    case ViewMode::Binary: return "binary";
    case ViewMode::Distance: return "distance";
    case ViewMode::Labels: return "labels";
    case ViewMode::Guidance: return "guidance";
    case ViewMode::Chi: return "chi";
    case ViewMode::Texture: return "texture";
  }
  return "?";
}

std::optional<ViewMode> parseMode(std::string_view name) {
  for (ViewMode m : kAllModes)
    if (name == modeName(m)) return m;
  return std::nullopt;
}

TileKind modeTileKind(ViewMode m) {
  switch (m) {
    case ViewMode::Field:
    case ViewMode::Binary: return TileKind::Core;
    case ViewMode::Texture: return TileKind::Texture;
    default: return TileKind::Padded;
  }
}

int shaderMode(ViewMode m) {
  switch (m) {
    case ViewMode::Field: return gpu::kViewModeField;
    case ViewMode::Binary: return gpu::kViewModeBinary;
    case ViewMode::Distance: return gpu::kViewModeDistance;
    case ViewMode::Labels: return gpu::kViewModeLabels;
    case ViewMode::Guidance: return gpu::kViewModeGuidance;
    case ViewMode::Chi: return gpu::kViewModeChi;
    case ViewMode::Texture: return gpu::kViewModeTexture;
  }
  return gpu::kViewModeBinary;
}

}  // namespace spt::viewer
