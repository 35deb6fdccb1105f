#include "app/viewer/tile_cache.h"

#include <limits>
#include <stdexcept>

namespace spt::viewer {

int tileSize(TileKind kind) {
  switch (kind) {
    // 256, not 128: a PPTBF window pays ≈ 6 ms of its own on lavapipe (the point cache of the
    // cells around it, the passes' dispatches): `spt bench pptbf` of stones, 128² 12.0 ms against
    // 256² 28.9 ms (0.73 against 0.44 µs a pixel); the first 1280×720 view 1015–1160 → 850–990 ms.
    case TileKind::Core: return 256;
    case TileKind::Padded: return 256;   // large: the padding costs (256 + 2·38)² / 256² = 1.68× the core
    case TileKind::Texture: return 256;  // one synthesis per tile (in parts): small windows pay the levels' padding
    // Small: a preview is wanted at once after an edit, and tiles of 128² (1024² screen pixels)
    // made a 1280×720 view compute ≈ 98 k preview pixels where it shows ≈ 14 k.
    case TileKind::Preview: return 32;
  }
  return 128;
}

TileCache::TileCache(vk::Context& ctx, size_t budgetBytes, const structure::JfaConfig& jfa)
    : ctx_(ctx), budget_(budgetBytes), jfa_(jfa), pad_(structure::jfaPadding(jfa)) {}

TileCache::~TileCache() {
  tiles_.clear();
  for (auto& s : slots_) ctx_.retire(std::move(s));  // pending sequences may still use them
}

size_t TileCache::slotBytes(TileKind kind, int pad) {
  const size_t t = size_t(tileSize(kind));
  switch (kind) {
    case TileKind::Core:
    case TileKind::Preview: return t * t * (4 + 4 + 4);  // field, binary, display
    case TileKind::Padded: {
      const size_t p = t + 2 * size_t(pad);
      return p * p * (4 + 4 + 4 + 8 + 4 + 16) + t * t * 4;  // field, ℓ, binary, 2 seed words, distance, guidance; display
    }
    case TileKind::Texture: return t * t * (16 + 4);
  }
  return 0;
}

std::unique_ptr<Slot> TileCache::makeSlot(TileKind kind) {
  auto s = std::make_unique<Slot>();
  s->kind = kind;
  s->size = tileSize(kind);
  s->pad = kind == TileKind::Padded ? pad_ : 0;
  s->pitch = s->size + 2 * s->pad;
  const size_t px = size_t(s->pitch) * size_t(s->pitch);
  switch (kind) {
    case TileKind::Core:
    case TileKind::Preview:
      s->field = vk::Buffer(ctx_, px * sizeof(float));
      s->threshold = std::make_unique<structure::ThresholdPass>(ctx_, s->field, s->size, s->size);
      break;
    case TileKind::Padded:
      s->field = vk::Buffer(ctx_, px * sizeof(float));
      s->label = vk::Buffer(ctx_, px * sizeof(float));
      s->structure =
          std::make_unique<structure::StructurePipeline>(ctx_, s->field, s->label, s->size, s->size, jfa_);
      s->structure->setGuidanceCoreOnly();  // the display shows the core (a χ change: 0.6× the pixels)
      break;
    case TileKind::Texture:
      s->colour = vk::Buffer(ctx_, px * 16);
      break;
  }
  // Also a texel buffer: view_resample.comp fetches it (one vector gather per fetch on lavapipe).
  s->display = vk::Buffer(ctx_, size_t(s->size) * s->size * 4, vk::MemoryUse::Device,
                          VK_BUFFER_USAGE_UNIFORM_TEXEL_BUFFER_BIT);
  s->bytes = slotBytes(kind, pad_);
  return s;
}

Tile* TileCache::find(const TileKey& key) {
  auto it = tiles_.find(key);
  return it == tiles_.end() ? nullptr : it->second.get();
}

Tile& TileCache::get(const TileKey& key) {
  auto& t = tiles_[key];
  if (!t) {
    t = std::make_unique<Tile>();
    t->key = key;
    t->serial = nextSerial_++;
  }
  return *t;
}

void TileCache::drop(const TileKey& key) {
  auto it = tiles_.find(key);
  if (it == tiles_.end()) return;
  if (it->second->slot) free_.push_back(it->second->slot);
  tiles_.erase(it);
}

void TileCache::freeSlot(Slot* slot) {
  for (auto it = slots_.begin(); it != slots_.end(); ++it)
    if (it->get() == slot) {
      bytesUsed_ -= slot->bytes;
      ctx_.retire(std::move(*it));
      slots_.erase(it);
      return;
    }
}

void TileCache::dropKind(TileKind kind) {
  for (auto it = tiles_.begin(); it != tiles_.end();) {
    if (it->first.kind == kind) {
      if (it->second->slot) free_.push_back(it->second->slot);
      it = tiles_.erase(it);
    } else {
      ++it;
    }
  }
  for (auto it = free_.begin(); it != free_.end();) {
    if ((*it)->kind == kind) {
      freeSlot(*it);
      it = free_.erase(it);
    } else {
      ++it;
    }
  }
}

bool TileCache::assignSlot(Tile& tile, uint64_t frame) {
  if (tile.slot) return true;
  const TileKind kind = tile.key.kind;
  // 1. A free slot of the kind.
  for (auto it = free_.begin(); it != free_.end(); ++it)
    if ((*it)->kind == kind) {
      tile.slot = *it;
      free_.erase(it);
      return true;
    }
  // 2. A new slot within the budget (free slots of other kinds are released first).
  const size_t need = slotBytes(kind, pad_);
  while (bytesUsed_ + need > budget_ && !free_.empty()) {
    freeSlot(free_.back());
    free_.pop_back();
  }
  if (bytesUsed_ + need <= budget_) {
    slots_.push_back(makeSlot(kind));
    bytesUsed_ += need;
    tile.slot = slots_.back().get();
    return true;
  }
  // 3. The least recently used tile not used this frame: the same kind gives its slot; another
  //    kind frees its slot and makes room (possibly several).
  for (;;) {
    Tile* lru = nullptr;
    for (auto& [k, t] : tiles_)
      if (t->slot && t->lastUsedFrame < frame && t.get() != &tile &&
          (!lru || t->lastUsedFrame < lru->lastUsedFrame || (t->lastUsedFrame == lru->lastUsedFrame && t->pendingSequences < lru->pendingSequences)))
        lru = t.get();
    if (!lru) return false;
    Slot* s = lru->slot;
    const TileKey evicted = lru->key;
    tiles_.erase(evicted);
    if (s->kind == kind) {
      tile.slot = s;
      return true;
    }
    freeSlot(s);
    if (bytesUsed_ + need <= budget_) {
      slots_.push_back(makeSlot(kind));
      bytesUsed_ += need;
      tile.slot = slots_.back().get();
      return true;
    }
  }
}

}  // namespace spt::viewer
