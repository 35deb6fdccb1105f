#pragma once
// Connected components of an exemplar's binary structure and their labels (the exemplar side of
// the guidance; spec §9.4 describes what the authors' code did, this is the documented version).
//
// Components: 8-connected sets of foreground pixels, numbered 1..K in scan order of their first
// pixel (j = 0 bottom row first, i increasing within a row). Their "first pixel" (the component's
// key) is therefore its lowest row's leftmost pixel.
//
// Size filter (spec §9.4, parameters below): with the bounding box [minX, maxX] × [minY, maxY]
// (inclusive) and its extents ex = maxX − minX + 1, ey = maxY − minY + 1, a component is KEPT if
//   (ex > minBox and ey > minBox and the box is at least borderMargin pixels away from every
//    image border, i.e. minX ≥ m, minY ≥ m, maxX ≤ W−1−m, maxY ≤ H−1−m)
//   or ex > bigBox or ey > bigBox.
// So small blobs and small fragments cut by the image border are dropped; big ones always stay.
//
// Labels (exemplarLabels): 0 = background. Each kept component draws ℓ = hash(seed, first pixel)
// / 2^32 ∈ [0, 1) (componentValue; no rand()), then
//   nLabels > 0: label = labelFromValue(ℓ, nLabels) = 1 + min(trunc(nLabels·ℓ), nLabels − 1),
//               the same quantization as the procedural side (guidance_reference.h);
//   nLabels = 0: every kept component its own label 1..K', in increasing order of ℓ (ties: scan
//               order), i.e. a seeded shuffle, like the authors' one random value per component.
// As in the authors' code the components are found on the structure eroded once by the 3×3
// square (so thin bridges do not merge blobs; `erode` = false skips that), and each kept
// component writes its label onto its 3×3 dilation, restricted to the foreground of the input
// structure; later components (scan order) overwrite earlier ones. Foreground pixels reached by no
// kept component keep label 0.
#include <cstdint>
#include <vector>

#include "engine/structure/grid.h"

namespace spt::structure {

struct Component {
  int firstX = 0, firstY = 0;  // first pixel in scan order: the component's key
  int size = 0;                // pixels
  int minX = 0, minY = 0, maxX = 0, maxY = 0;  // inclusive bounding box
};

struct Components {
  Grid<int32_t> id;          // 0 = background, k ≥ 1 = list[k − 1]
  std::vector<Component> list;
};

Components connectedComponents(const Binary& structure);  // 8-connected, scan order

struct ComponentFilter {
  int minBox = 20;
  int borderMargin = 4;
  int bigBox = 100;
};
bool keptBySizeFilter(const Component& c, int width, int height, const ComponentFilter& filter);

// 32-bit hash of (seed, x, y), well mixed (integer finalizer rounds); deterministic, no state.
uint32_t hash3(uint32_t seed, uint32_t x, uint32_t y);
float componentValue(uint32_t seed, const Component& c);  // ℓ ∈ [0, 1), multiple of 2^-24

struct LabelOptions {
  uint32_t seed = 0;
  int nLabels = 0;  // 0: one label per kept component
  ComponentFilter filter;
  bool erode = true;
};

struct ExemplarLabels {
  Grid<uint32_t> label;      // per pixel, 0 = background
  int nLabels = 0;           // labels are in [0, nLabels]
  int keptCount = 0;         // kept components
  Components components;     // of the (eroded) structure, before the filter
  std::vector<bool> kept;    // per component
};
ExemplarLabels exemplarLabels(const Binary& structure, const LabelOptions& options = {});

}  // namespace spt::structure
