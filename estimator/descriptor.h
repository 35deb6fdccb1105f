#pragma once
// Structure descriptors of binary images (docs/estimator.md, "Descriptors"): integer counts per
// tile — two-point coincidences at a table of displacements, and run (chord) lengths along four
// directions for both phases — turned into bytes round(255 · num / den) with integer arithmetic.
// The device computes them (descriptor_pass.h, shaders/db_*.comp); this file defines the designs
// and holds the plain C++ reference the tests compare the device with (per-pixel loops, no bit
// tricks), and the host transform into the space the FLANN index searches.
#include <cstdint>
#include <optional>
#include <span>
#include <string>
#include <vector>

namespace spt::estimator {

namespace dbgpu {
using uint = uint32_t;
#include "shaders/include/db_interface.h"
}  // namespace dbgpu

enum class DescriptorId : uint32_t {
  S2 = 1,      // two-point function: P(foreground at x + d | foreground at x) on a polar grid of d
  Chords = 2,  // run-length distributions along 0°, 90°, 45°, 135°, foreground and background
  Mixed = 3,   // both, each on a coarser grid
};

struct Feature {  // one descriptor byte (db_interface.h DB_FEATURE_FIELDS)
  int32_t kind, a, na, b, nb, pad0 = 0, pad1 = 0, pad2 = 0;
};
static_assert(sizeof(Feature) == 32);

struct Displacement {
  int32_t dx, dy;
};

struct DescriptorDesign {
  DescriptorId id;
  std::string name;                         // "s2", "chords", "mixed"
  std::vector<Displacement> displacements;  // entry 0 is (0, 0)
  std::vector<Feature> features;            // one per byte
  // Index space: feature byte i → weight[i] · f(byte / 255), f = sqrt for run-length fractions
  // (Hellinger distance between the distributions), identity otherwise.
  std::vector<float> weight;
  std::vector<uint8_t> sqrtOf;
  int bytes() const { return int(features.size()); }
  int words() const { return (bytes() + 3) / 4; }
  // `bytes()` floats of the index space.
  void toIndexSpace(const uint8_t* descriptor, float* out) const;
};

const DescriptorDesign& descriptorDesign(DescriptorId id);
std::optional<DescriptorId> descriptorByName(const std::string& name);  // "s2", "chords", "mixed"
std::vector<DescriptorId> allDescriptors();
inline constexpr DescriptorId kDefaultDescriptor = DescriptorId::Mixed;

// A bit-packed binary image (db_interface.h layout: y = 0 the bottom row).
struct PackedImage {
  int width = 0, height = 0, stride = 0;
  std::vector<uint32_t> words;
  bool at(int x, int y) const { return (words[size_t(y) * stride + size_t(x >> 5)] >> (x & 31)) & 1u; }
};
// From 0/1 (or any non-zero = foreground) pixels, index x + y·width, y = 0 the bottom row.
PackedImage packBinary(std::span<const uint8_t> pixels, int width, int height);

struct Tile {
  int x0, y0, width, height;
};
// The tiles an image is described by: tileSize² windows spread evenly over it (overlapping where
// the size is not a multiple), or the whole side where it is smaller than tileSize.
std::vector<Tile> tilesFor(int width, int height, int tileSize);

// Reference: the kDbCountWords counts of one tile.
std::vector<uint32_t> referenceTileCounts(const PackedImage& image, const Tile& tile,
                                          std::span<const Displacement> displacements);

struct DescriptorValue {
  std::vector<uint8_t> bytes;
  uint32_t foreground = 0, pixels = 0;  // over the tiles
  double coverage() const { return pixels ? double(foreground) / pixels : 0.0; }
};
// Integer finalization of the summed counts (the same arithmetic as db_finalize.comp).
DescriptorValue finalizeCounts(const DescriptorDesign& design, std::span<const uint32_t> tileCounts, int tiles,
                               uint32_t pixels);
// Reference descriptor of a whole image.
DescriptorValue referenceDescribe(const DescriptorDesign& design, const PackedImage& image, int tileSize);

// Run length L ≥ 1 → bin min(max(floor(2·log2 L) − 1, 0), kDbChordBins − 1).
int chordBin(uint32_t length);

}  // namespace spt::estimator
