#include "estimator/descriptor.h"

#include <algorithm>
#include <bit>
#include <cmath>
#include <numbers>
#include <stdexcept>

namespace spt::estimator {
namespace {

using namespace dbgpu;

constexpr float kCoverageWeight = 4.0f;

// Displacements on a polar grid: every radius at `angles` directions in [0, π) (the two-point
// function is symmetric: S(d) = S(−d)), rounded to whole pixels, duplicates dropped.
std::vector<Displacement> polarGrid(std::initializer_list<double> radii, int angles) {
  std::vector<Displacement> out = {{0, 0}};
  for (double r : radii)
    for (int a = 0; a < angles; ++a) {
      const double t = std::numbers::pi * double(a) / double(angles);
      const Displacement d{int32_t(std::lround(r * std::cos(t))), int32_t(std::lround(r * std::sin(t)))};
      if (std::none_of(out.begin(), out.end(), [&](const Displacement& e) { return e.dx == d.dx && e.dy == d.dy; }))
        out.push_back(d);
    }
  if (out.size() > size_t(kDbMaxDisplacements)) throw std::logic_error("polarGrid: too many displacements");
  return out;
}

void addCoverage(DescriptorDesign& d) {
  d.features.push_back({kFeatureCoverage, 0, 1, 0, 0});  // N11 of (0, 0) = foreground pixels
  d.weight.push_back(kCoverageWeight);
  d.sqrtOf.push_back(0);
}

void addTwoPoint(DescriptorDesign& d) {
  for (int k = 1; k < int(d.displacements.size()); ++k) {
    d.features.push_back({kFeatureRatio, 2 * k, 1, 2 * k + 1, 1});
    d.weight.push_back(1.0f);
    d.sqrtOf.push_back(0);
  }
}

// Run-length fractions: the share of a phase's pixels (along a direction) that lie in runs of
// each length bin; `merge` adjacent bins per byte.
void addChords(DescriptorDesign& d, int merge) {
  for (int dir = 0; dir < kDbChordDirections; ++dir)
    for (int phase = 0; phase < 2; ++phase) {
      const int base = kDbChordBase + (dir * 2 + phase) * kDbChordBins;
      for (int b = 0; b < kDbChordBins; b += merge) {
        d.features.push_back({kFeatureRatio, base + b, std::min(merge, kDbChordBins - b), base, kDbChordBins});
        d.weight.push_back(1.0f);
        d.sqrtOf.push_back(1);
      }
    }
}

std::vector<DescriptorDesign> makeDesigns() {
  std::vector<DescriptorDesign> all;
  {
    DescriptorDesign d{DescriptorId::S2, "s2", polarGrid({1, 2, 3, 4, 6, 8, 11, 16, 23, 32, 45}, 8), {}, {}, {}};
    addCoverage(d);
    addTwoPoint(d);
    all.push_back(std::move(d));
  }
  {
    DescriptorDesign d{DescriptorId::Chords, "chords", {{0, 0}}, {}, {}, {}};
    addCoverage(d);
    addChords(d, 1);
    all.push_back(std::move(d));
  }
  {
    DescriptorDesign d{DescriptorId::Mixed, "mixed", polarGrid({1, 2, 4, 8, 16, 32}, 8), {}, {}, {}};
    addCoverage(d);
    addTwoPoint(d);
    addChords(d, 2);
    all.push_back(std::move(d));
  }
  for (const DescriptorDesign& d : all)
    if (d.words() > kDbMaxDescriptorWords) throw std::logic_error("descriptor design too large");
  return all;
}

const std::vector<DescriptorDesign>& designs() {
  static const std::vector<DescriptorDesign> all = makeDesigns();
  return all;
}

// round(255 · num / den) in integers (den > 0), as db_finalize.comp.
uint8_t quantize(uint64_t num, uint64_t den) {
  if (den == 0) return 0;
  const uint64_t q = (510 * num + den) / (2 * den);
  return uint8_t(std::min<uint64_t>(q, 255));
}

}  // namespace

void DescriptorDesign::toIndexSpace(const uint8_t* descriptor, float* out) const {
  for (int i = 0; i < bytes(); ++i) {
    const float v = float(descriptor[i]) / 255.0f;
    out[i] = weight[size_t(i)] * (sqrtOf[size_t(i)] ? std::sqrt(v) : v);
  }
}

const DescriptorDesign& descriptorDesign(DescriptorId id) {
  for (const DescriptorDesign& d : designs())
    if (d.id == id) return d;
  throw std::invalid_argument("unknown descriptor id " + std::to_string(uint32_t(id)));
}

std::optional<DescriptorId> descriptorByName(const std::string& name) {
  for (const DescriptorDesign& d : designs())
    if (d.name == name) return d.id;
  return std::nullopt;
}

std::vector<DescriptorId> allDescriptors() {
  std::vector<DescriptorId> ids;
  for (const DescriptorDesign& d : designs()) ids.push_back(d.id);
  return ids;
}

PackedImage packBinary(std::span<const uint8_t> pixels, int width, int height) {
  if (width < 1 || height < 1 || pixels.size() != size_t(width) * height)
    throw std::invalid_argument("packBinary: size mismatch");
  PackedImage img;
  img.width = width;
  img.height = height;
  img.stride = (width + 31) / 32;
  img.words.assign(size_t(img.stride) * height, 0u);
  for (int y = 0; y < height; ++y)
    for (int x = 0; x < width; ++x)
      if (pixels[size_t(y) * width + x]) img.words[size_t(y) * img.stride + size_t(x >> 5)] |= 1u << (x & 31);
  return img;
}

std::vector<Tile> tilesFor(int width, int height, int tileSize) {
  auto place = [&](int n) {
    std::vector<std::pair<int, int>> out;  // (start, size)
    if (n <= tileSize) return std::vector<std::pair<int, int>>{{0, n}};
    const int count = (n + tileSize - 1) / tileSize;
    for (int i = 0; i < count; ++i) out.push_back({(i * (n - tileSize) + (count - 1) / 2) / (count - 1), tileSize});
    return out;
  };
  std::vector<Tile> tiles;
  for (const auto& [y0, h] : place(height))
    for (const auto& [x0, w] : place(width)) tiles.push_back({x0, y0, w, h});
  return tiles;
}

int chordBin(uint32_t length) {
  const int m = std::bit_width(length) - 1;  // floor(log2 L)
  const int half = uint64_t(length) * length >= (uint64_t(1) << (2 * m + 1)) ? 1 : 0;
  return std::clamp(2 * m + half - 1, 0, kDbChordBins - 1);
}

std::vector<uint32_t> referenceTileCounts(const PackedImage& image, const Tile& t,
                                          std::span<const Displacement> displacements) {
  std::vector<uint32_t> c(kDbCountWords, 0u);
  auto at = [&](int x, int y) { return image.at(t.x0 + x, t.y0 + y); };
  // Two-point coincidences: pairs (p, p + d) with both ends in the tile.
  for (size_t k = 0; k < displacements.size(); ++k) {
    const int dx = displacements[k].dx, dy = displacements[k].dy;
    uint32_t n11 = 0, n1 = 0;
    for (int y = 0; y < t.height; ++y)
      for (int x = 0; x < t.width; ++x) {
        const int x2 = x + dx, y2 = y + dy;
        if (x2 < 0 || x2 >= t.width || y2 < 0 || y2 >= t.height || !at(x, y)) continue;
        ++n1;
        n11 += at(x2, y2) ? 1u : 0u;
      }
    c[2 * k] = n11;
    c[2 * k + 1] = n1;
  }
  // Runs along each direction: maximal sequences of equal pixels on each line of the tile.
  const int steps[kDbChordDirections][2] = {{1, 0}, {0, 1}, {1, 1}, {-1, 1}};
  for (int dir = 0; dir < kDbChordDirections; ++dir) {
    const int sx = steps[dir][0], sy = steps[dir][1];
    std::vector<std::pair<int, int>> starts;  // every pixel whose predecessor is outside the tile
    for (int y = 0; y < t.height; ++y)
      for (int x = 0; x < t.width; ++x) {
        const int px = x - sx, py = y - sy;
        if (px < 0 || px >= t.width || py < 0 || py >= t.height) starts.push_back({x, y});
      }
    for (const auto& [x0, y0] : starts) {
      int x = x0, y = y0;
      bool phase = at(x, y);
      uint32_t length = 0;
      while (x >= 0 && x < t.width && y >= 0 && y < t.height) {
        const bool v = at(x, y);
        if (v != phase) {
          c[size_t(kDbChordBase + (dir * 2 + int(phase)) * kDbChordBins + chordBin(length))] += length;
          phase = v;
          length = 0;
        }
        ++length;
        x += sx;
        y += sy;
      }
      c[size_t(kDbChordBase + (dir * 2 + int(phase)) * kDbChordBins + chordBin(length))] += length;
    }
  }
  return c;
}

DescriptorValue finalizeCounts(const DescriptorDesign& design, std::span<const uint32_t> tileCounts, int tiles,
                               uint32_t pixels) {
  if (tileCounts.size() != size_t(tiles) * kDbCountWords) throw std::invalid_argument("finalizeCounts: size");
  auto sum = [&](int first, int n) {
    uint64_t s = 0;
    for (int t = 0; t < tiles; ++t)
      for (int i = 0; i < n; ++i) s += tileCounts[size_t(t) * kDbCountWords + size_t(first + i)];
    return s;
  };
  DescriptorValue v;
  v.pixels = pixels;
  v.foreground = uint32_t(sum(0, 1));
  for (const Feature& f : design.features) {
    const uint64_t num = sum(f.a, f.na);
    const uint64_t den = f.kind == kFeatureCoverage ? pixels : sum(f.b, f.nb);
    v.bytes.push_back(quantize(num, den));
  }
  return v;
}

DescriptorValue referenceDescribe(const DescriptorDesign& design, const PackedImage& image, int tileSize) {
  const std::vector<Tile> tiles = tilesFor(image.width, image.height, tileSize);
  std::vector<uint32_t> counts;
  uint32_t pixels = 0;
  for (const Tile& t : tiles) {
    const std::vector<uint32_t> c = referenceTileCounts(image, t, design.displacements);
    counts.insert(counts.end(), c.begin(), c.end());
    pixels += uint32_t(t.width) * uint32_t(t.height);
  }
  return finalizeCounts(design, counts, int(tiles.size()), pixels);
}

}  // namespace spt::estimator
