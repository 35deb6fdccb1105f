#pragma once
// Two materials across a transition map (Recipe::exemplarB; docs/transitions.md §5): two
// syntheses over the same target structure, one per exemplar, composited per output pixel by a
// material mask: pixel x takes exemplar B where ℓ(x) < t(x), ℓ the structure's per-cell random
// value (the transition's when the structure changes too) and t the map, so every cell turns to B
// once t passes its own ℓ.
#include <cstdint>
#include <vector>

#include "engine/synthesis/recipe.h"
#include "engine/synthesis/session.h"
#include "engine/vk/context.h"

namespace spt::synthesis {

// The mask of the recipe's window (1 = B), bottom-up rows; the recipe's scale must be resolved.
std::vector<uint8_t> materialMask(vk::Context& ctx, const Recipe& r);
// Tile `a` (material A's synthesis) takes B's albedo and coordinates where the mask says B; `b`
// is the same rect of material B's synthesis.
void compositeMaterials(SessionTile& a, const SessionTile& b, const std::vector<uint8_t>& mask, const Recipe& r);

}  // namespace spt::synthesis
