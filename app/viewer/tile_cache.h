#pragma once
// The viewer's tile cache: world-aligned tiles per zoom level, each in a Slot that owns its
// device buffers and passes, least recently used tiles evicted under a memory budget.
//
// A tile is identified by its kind, level, position and the GENERATION of what it shows (the
// PPTBF parameters for structure tiles, the synthesis inputs for texture tiles): a parameter edit
// makes new keys, and the old tiles stay on screen as previews until the new ones replace them.
// Threshold, χ, ε and label count are not part of the key: a tile keeps its PPTBF field and
// re-runs only the passes after it (ThresholdPass / StructurePipeline) in place.
//
// Geometry. Level z has 2^z world units per tile pixel (the same world units as `spt render`).
// Tile (tx, ty) of size T covers tile pixels i, j in [0, T): world X = (tx·T + i)·2^z, Y likewise
// (y up). Texture tiles use level 0 only, at the synthesis scale s (output pixels, as `spt synth`).
#include <compare>
#include <cstdint>
#include <map>
#include <memory>
#include <vector>

#include "engine/structure/structure_pipeline.h"
#include "engine/structure/threshold_pass.h"
#include "engine/vk/buffer.h"
#include "engine/vk/context.h"

namespace spt::viewer {

enum class TileKind : uint8_t {
  Core,     // the PPTBF of the tile alone + its binary (field, binary modes)
  Padded,   // the PPTBF of the tile grown by the jump-flood padding + the whole structure stage
  Texture,  // a window synthesized by the Synthesizer (texture mode)
  Preview,  // a small Core tile at a coarser level: the magnified preview under missing fine tiles
};
inline bool isCoreLike(TileKind kind) { return kind == TileKind::Core || kind == TileKind::Preview; }
int tileSize(TileKind kind);  // core pixels per side

struct TileKey {
  TileKind kind = TileKind::Core;
  int level = 0;
  int64_t tx = 0, ty = 0;
  uint64_t generation = 0;
  auto operator<=>(const TileKey&) const = default;
};

// A tile's persistent device state (reused by later tiles of the same kind).
struct Slot {
  TileKind kind = TileKind::Core;
  int size = 0;   // core pixels per side
  int pad = 0;    // padding on every side of the buffers (Padded: the jump-flood padding)
  int pitch = 0;  // size + 2·pad: row length of every buffer
  vk::Buffer field, label;  // PPTBF value and ℓ over the padded tile (Core: field only)
  vk::Buffer colour;        // Texture: the first map's RGBA of the core
  std::unique_ptr<structure::ThresholdPass> threshold;      // Core
  std::unique_ptr<structure::StructurePipeline> structure;  // Padded
  vk::Buffer display;       // the compositor's colour-mapped core (compositor.h), top row first
  // The compositor's descriptor sets over these buffers, and what the display holds.
  VkDescriptorSet tileSet = VK_NULL_HANDLE;
  uint64_t setsGeneration = 0;
  int displayMode = -1, displayLabels = 0;
  uint64_t displayContent = 0, displayParams = 0;
  bool displayBgra = false;
  size_t bytes = 0;
};

struct Tile {
  TileKey key;
  uint64_t serial = 0;  // unique: completions check it (a slot may change hands meanwhile)
  Slot* slot = nullptr;
  int rows = 0;             // rows of the PPTBF window (core or padded)
  int rowsSubmitted = 0;    // rows recorded so far
  int rowsDone = 0;         // rows whose sequences finished
  bool fieldDone() const { return rows > 0 && rowsDone == rows; }
  // What the structure outputs hold (valid once `structured`); structure tiles only.
  bool structured = false;
  structure::StructureSettings settings{};
  bool structurePending = false;  // a structure record is in flight
  uint64_t contentVersion = 0;    // bumped whenever what the slot holds changes (its display follows)
  bool textureDone = false;       // Texture: the synthesis finished
  bool textureSubmitted = false;
  int pendingSequences = 0;
  uint64_t lastUsedFrame = 0;
};

class TileCache {
 public:
  TileCache(vk::Context& ctx, size_t budgetBytes, const structure::JfaConfig& jfa);
  ~TileCache();

  Tile* find(const TileKey& key);
  Tile& get(const TileKey& key);  // finds or creates (without a slot)
  // The newest generation ≤ `key.generation` of the same place with something to show (per
  // `usable`), or null.
  template <class Usable>
  Tile* newestUsable(TileKey key, Usable usable);
  // Gives `tile` a slot of its kind: a free one, a new one within the budget, or the slot of the
  // least recently used tile not used in frame `frame` (that tile is dropped). False when every
  // slot is in use this frame.
  bool assignSlot(Tile& tile, uint64_t frame);
  void drop(const TileKey& key);  // forgets a tile; its slot becomes free
  // Drops every tile (and frees every slot) of `kind`, e.g. when texture inputs change.
  void dropKind(TileKind kind);

  size_t tileCount() const { return tiles_.size(); }
  size_t bytesUsed() const { return bytesUsed_; }
  size_t budgetBytes() const { return budget_; }
  void setBudget(size_t bytes) { budget_ = bytes; }
  int padding() const { return pad_; }
  const structure::JfaConfig& jfa() const { return jfa_; }
  std::map<TileKey, std::unique_ptr<Tile>>& tiles() { return tiles_; }

 private:
  std::unique_ptr<Slot> makeSlot(TileKind kind);
  static size_t slotBytes(TileKind kind, int pad);
  void freeSlot(Slot* slot);

  vk::Context& ctx_;
  size_t budget_;
  structure::JfaConfig jfa_;
  int pad_;
  uint64_t nextSerial_ = 1;
  std::map<TileKey, std::unique_ptr<Tile>> tiles_;
  std::vector<std::unique_ptr<Slot>> slots_;
  std::vector<Slot*> free_;
  size_t bytesUsed_ = 0;
};

template <class Usable>
Tile* TileCache::newestUsable(TileKey key, Usable usable) {
  // Keys of one place differ only in the generation, the last member: they are contiguous.
  auto it = tiles_.upper_bound(key);
  while (it != tiles_.begin()) {
    --it;
    const TileKey& k = it->first;
    if (k.kind != key.kind || k.level != key.level || k.tx != key.tx || k.ty != key.ty) break;
    if (usable(*it->second)) return it->second.get();
  }
  return nullptr;
}

}  // namespace spt::viewer
