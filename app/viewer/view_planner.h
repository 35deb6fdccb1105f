#pragma once
// What one frame draws and which tiles it wants computed, from the camera and the mode.
//
// Fine tiles: the mode's kind at the camera's level (texture: the synthesis scale), every one the
// view touches, nearest to the view's centre first. Where a fine tile of the current generation
// has nothing to show yet, the frame draws the best preview it has, magnified: a Preview tile
// kPreviewLevels coarser (current generation), else an older generation of the fine tile or of the
// preview. Previews are drawn first, then (after a barrier) the fine tiles.
#include <cstdint>
#include <vector>

#include "app/viewer/compositor.h"
#include "app/viewer/tile_cache.h"
#include "app/viewer/view_camera.h"
#include "app/viewer/view_mode.h"

namespace spt::viewer {

inline constexpr int kPreviewLevels = 3;  // previews are 8× coarser: a 32² Preview tile covers 256² screen pixels

struct PlanInputs {
  ViewCamera camera;
  ViewMode mode = ViewMode::Binary;
  uint64_t structureGeneration = 0;  // current generation of structure tiles
  uint64_t textureGeneration = 0;    // current generation of texture tiles
  double textureScale = 1.0;         // world units per texture output pixel
  int nLabels = 1;
  int textureChannels = 3;
};

struct ViewPlan {
  std::vector<TileDraw> previews, fine;  // compositor draws: previews first, then fine tiles
  std::vector<TileKey> fineWanted;     // current-generation fine tiles in view, by priority
  std::vector<TileKey> previewWanted;  // current-generation previews under fine tiles not shown yet
  std::vector<TileKey> prefetch;       // a ring of fine tiles around the view, and previews around it
  std::vector<TileKey> visiblePositions;  // fine keys of every visible position (for coverage)
  std::vector<bool> positionCovered;      // ... whether it shows something
  std::vector<bool> positionCurrent;      // ... whether that is of the current generation
  int visibleFine = 0;
};

// `complete(tile)`: shows the current settings; `showable(tile)`: has something to show.
template <class Complete, class Showable>
ViewPlan planView(const PlanInputs& in, TileCache& cache, uint64_t frame, Complete complete, Showable showable);

// The screen rectangle a tile covers (a pixel wider on each side; the shader clips exactly).
glm::ivec4 tileScreenRect(const ViewCamera& cam, double wx, double wy, double tileScale, int tileSize);

}  // namespace spt::viewer

#include "app/viewer/view_planner_impl.h"
