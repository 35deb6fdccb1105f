#pragma once
// planView's body (a template over the tile predicates); included by view_planner.h.
#include <algorithm>
#include <cmath>

#include "app/viewer/tile_geometry.h"

namespace spt::viewer {

inline TileGeometry geometryOf(TileKind kind, int level, double textureScale) {
  return {kind == TileKind::Texture ? textureScale : std::ldexp(1.0, level), tileSize(kind)};
}

template <class Complete, class Showable>
ViewPlan planView(const PlanInputs& in, TileCache& cache, uint64_t frame, Complete complete, Showable showable) {
  ViewPlan plan;
  const ViewCamera& cam = in.camera;
  const TileKind kind = modeTileKind(in.mode);
  const bool texture = in.mode == ViewMode::Texture;
  const int level = texture ? 0 : std::clamp(cam.level(), -3, 6);
  const uint64_t gen = texture ? in.textureGeneration : in.structureGeneration;
  const TileGeometry g = geometryOf(kind, level, in.textureScale);
  const int previewLevel = std::clamp(cam.level(), -3, 6) + kPreviewLevels;
  const TileGeometry pg = geometryOf(TileKind::Preview, previewLevel, 1.0);
  const int fineMode = shaderMode(in.mode);
  const int previewMode = in.mode == ViewMode::Field ? gpu::kViewModeField
                          : texture                  ? gpu::kViewModeTexturePreview
                                                     : gpu::kViewModeBinary;

  const double x0 = cam.ox, x1 = cam.ox + (cam.width - 1) * cam.scale;
  const double y0 = cam.oy, y1 = cam.oy + (cam.height - 1) * cam.scale;
  int64_t tx0, tx1, ty0, ty1;
  tileRange(x0, x1, g, tx0, tx1);
  tileRange(y0, y1, g, ty0, ty1);
  const double cx = 0.5 * (x0 + x1), cy = 0.5 * (y0 + y1);

  struct Pos {
    int64_t tx, ty;
    double d;
  };
  std::vector<Pos> positions;
  for (int64_t ty = ty0; ty <= ty1; ++ty)
    for (int64_t tx = tx0; tx <= tx1; ++tx) {
      const double mx = g.wx(tx) + 0.5 * g.size * g.scale - cx, my = g.wy(ty) + 0.5 * g.size * g.scale - cy;
      positions.push_back({tx, ty, mx * mx + my * my});
    }
  std::sort(positions.begin(), positions.end(), [](const Pos& a, const Pos& b) { return a.d < b.d; });

  int position = -1;  // the fine position being planned
  auto push = [&](const Tile& t, const TileGeometry& tg, int mode, glm::ivec4 clip) {
    TileDraw d;
    d.position = position;
    d.slot = t.slot;
    d.contentVersion = t.contentVersion;
    d.wx = tg.wx(t.key.tx);
    d.wy = tg.wy(t.key.ty);
    d.scale = tg.scale;
    d.size = tg.size;
    d.mode = mode;
    d.nLabels = mode == gpu::kViewModeTexture ? in.textureChannels : mode == gpu::kViewModeGuidance ? in.nLabels : 1;
    d.clip = clip;
    return d;
  };
  auto addPreviewsFor = [&](const glm::ivec4& rect, double wx0, double wy0, double wx1, double wy1, bool allowOld,
                            bool& covered) {
    // The previews under the part of the fine tile inside the view (not under its overhang): the
    // screen pixels that show the tile's pixels [wx0, wx1] lie within half a tile pixel of them.
    int64_t px0, px1, py0, py1;
    const double h = 0.5 * g.scale;
    tileRange(std::max(wx0 - h, x0), std::min(wx1 + h, x1), pg, px0, px1);
    tileRange(std::max(wy0 - h, y0), std::min(wy1 + h, y1), pg, py0, py1);
    for (int64_t py = py0; py <= py1; ++py)
      for (int64_t px = px0; px <= px1; ++px) {
        const TileKey pk{TileKind::Preview, previewLevel, px, py, in.structureGeneration};
        Tile* p = cache.find(pk);
        if (!p || !showable(*p)) {
          if (!allowOld) {
            if (std::find(plan.previewWanted.begin(), plan.previewWanted.end(), pk) == plan.previewWanted.end())
              plan.previewWanted.push_back(pk);
            continue;
          }
          p = cache.newestUsable(pk, showable);  // an older generation meanwhile
        }
        if (p && p->slot) {
          p->lastUsedFrame = frame;
          // Clipped to the preview's own rectangle too: a resample runs over its whole clip, and a
          // fine position overlaps a few previews.
          const glm::ivec4 pr = tileScreenRect(cam, pg.wx(px), pg.wy(py), pg.scale, pg.size);
          const glm::ivec4 clip{std::max(rect.x, pr.x), std::max(rect.y, pr.y), std::min(rect.z, pr.z),
                                std::min(rect.w, pr.w)};
          if (clip.z > clip.x && clip.w > clip.y) plan.previews.push_back(push(*p, pg, previewMode, clip));
          covered = true;
        }
      }
  };

  for (const Pos& pos : positions) {
    const TileKey key{kind, level, pos.tx, pos.ty, gen};
    position = int(plan.visiblePositions.size());
    plan.visiblePositions.push_back(key);
    ++plan.visibleFine;
    const double wx0 = g.wx(pos.tx), wy0 = g.wy(pos.ty);
    const double wx1 = wx0 + (g.size - 1) * g.scale, wy1 = wy0 + (g.size - 1) * g.scale;
    const glm::ivec4 rect = tileScreenRect(cam, wx0, wy0, g.scale, g.size);
    Tile& t = cache.get(key);
    t.lastUsedFrame = frame;
    if (!complete(t)) plan.fineWanted.push_back(key);
    if (showable(t) && t.slot) {
      plan.fine.push_back(push(t, g, fineMode, rect));
      plan.positionCovered.push_back(true);
      plan.positionCurrent.push_back(true);
      continue;
    }
    // Best first: the current preview, an older generation of this tile, an older preview.
    bool covered = false;
    addPreviewsFor(rect, wx0, wy0, wx1, wy1, false, covered);
    plan.positionCurrent.push_back(covered);
    if (!covered) {
      if (Tile* old = cache.newestUsable(key, showable); old && old->slot) {
        old->lastUsedFrame = frame;
        plan.previews.push_back(push(*old, g, fineMode, rect));
        covered = true;
      }
    }
    if (!covered) addPreviewsFor(rect, wx0, wy0, wx1, wy1, true, covered);
    plan.positionCovered.push_back(covered);
  }

  // Prefetch: the ring of fine tiles around the view, then previews one tile beyond the view.
  for (int64_t ty = ty0 - 1; ty <= ty1 + 1; ++ty)
    for (int64_t tx = tx0 - 1; tx <= tx1 + 1; ++tx)
      if (tx < tx0 || tx > tx1 || ty < ty0 || ty > ty1) plan.prefetch.push_back({kind, level, tx, ty, gen});
  {
    int64_t px0, px1, py0, py1;
    tileRange(x0, x1, pg, px0, px1);
    tileRange(y0, y1, pg, py0, py1);
    for (int64_t py = py0 - 1; py <= py1 + 1; ++py)
      for (int64_t px = px0 - 1; px <= px1 + 1; ++px)
        plan.prefetch.push_back({TileKind::Preview, previewLevel, px, py, in.structureGeneration});
  }
  return plan;
}

}  // namespace spt::viewer
