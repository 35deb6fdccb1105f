#pragma once
// The viewer's display modes (issue 14 item 3) and what each needs from the tiles.
#include <optional>
#include <string>
#include <string_view>

#include "app/viewer/tile_cache.h"

namespace spt::viewer {

enum class ViewMode { Field, Binary, Distance, Labels, Guidance, Chi, Texture };
inline constexpr ViewMode kAllModes[] = {ViewMode::Field,    ViewMode::Binary, ViewMode::Distance, ViewMode::Labels,
                                         ViewMode::Guidance, ViewMode::Chi,    ViewMode::Texture};

const char* modeName(ViewMode m);  // "field", "binary", "distance", "labels", "guidance", "chi", "texture"
std::optional<ViewMode> parseMode(std::string_view name);
// The kind of the fine tiles a mode shows.
TileKind modeTileKind(ViewMode m);
// The shader's mode constant (view_interface.h).
int shaderMode(ViewMode m);

}  // namespace spt::viewer
