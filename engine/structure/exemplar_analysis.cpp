#include "engine/structure/exemplar_analysis.h"


#include <cstdio>
#include <cstring>
#include <fstream>
#include <sstream>

#include "engine/io/atomic_file.h"
#include "engine/structure/structure_make.h"

namespace spt::structure {
namespace fs = std::filesystem;

namespace {

std::string sizeText(int w, int h) { return std::to_string(w) + "x" + std::to_string(h); }

int guessAlpha(const io::Image& image, int alphaChannel) {
  if (alphaChannel >= -1) return alphaChannel;
  return (image.channels == 2 || image.channels == 4) ? image.channels - 1 : -1;
}

std::vector<uint8_t> readBytes(const fs::path& path) {
  std::error_code ec;
  if (!fs::exists(path, ec)) throw io::IoError(path.string() + ": no such file");
  if (fs::is_directory(path, ec)) throw io::IoError(path.string() + ": is a directory, expected an image");
  std::ifstream in(path, std::ios::binary);
  if (!in) throw io::IoError(path.string() + ": cannot be read (" + std::strerror(errno) + ")");
  std::vector<uint8_t> bytes((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  if (in.bad()) throw io::IoError(path.string() + ": read failed");
  return bytes;
}

}  // namespace

io::Image readInputImage(const fs::path& path, int* alphaChannel, std::size_t maxPixels) {
  return io::readImage(path, maxPixels, /*unassociatedAlpha=*/true, alphaChannel);
}

void checkImageShape(const io::Image& image, const std::string& name, int alphaChannel) {
  if (image.width < kMinSide || image.height < kMinSide)
    throw StructureImageError(name + ": image is " + sizeText(image.width, image.height) + ", smaller than the " +
                              sizeText(kMinSide, kMinSide) + " minimum");
  if (image.width > kMaxSide || image.height > kMaxSide ||
      uint64_t(image.width) * uint64_t(image.height) > kMaxPixels)
    throw StructureImageError(name + ": image is " + sizeText(image.width, image.height) + ", larger than the limit (" +
                              std::to_string(kMaxSide) + " per side, " + std::to_string(kMaxPixels) + " pixels)");
  if (image.channels > 4)
    throw StructureImageError(name + ": image has " + std::to_string(image.channels) +
                              " channels; expected grey, grey+alpha, RGB or RGBA");
  const int alpha = guessAlpha(image, alphaChannel);
  if (alpha >= 0 && image.channels == 1)
    throw StructureImageError(name + ": the image has only an alpha channel; spt reads the colour channels, "
                              "white = foreground");
  if (alpha >= 0) {
    // Colour constant but alpha varying: the picture is in the alpha channel only.
    const int c = image.channels;
    const std::size_t n = std::size_t(image.width) * std::size_t(image.height);
    bool colourConstant = true, alphaConstant = true;
    for (std::size_t k = 1; k < n && (colourConstant || alphaConstant); ++k) {
      for (int ch = 0; ch < c; ++ch)
        if (ch != alpha && image.pixels[k * c + ch] != image.pixels[ch]) colourConstant = false;
      if (image.pixels[k * c + alpha] != image.pixels[alpha]) alphaConstant = false;
    }
    if (colourConstant && !alphaConstant)
      throw StructureImageError(name + ": the picture is in the alpha channel only (colour is constant); "
                                "spt reads the colour channels, white = foreground");
  }
}

Binary binaryStructureFromImage(const io::Image& image, const std::string& name, int alphaChannel) {
  if (image.bitsPerChannel != 8)
    throw StructureImageError(name + ": a structure must be an 8-bit image (this one is " +
                              std::to_string(image.bitsPerChannel) +
                              "-bit); make one from a photo with 'spt structure make'");
  checkImageShape(image, name, alphaChannel);
  const Grid<float> lum = luminance(image.pixels.data(), image.width, image.height, image.channels, true);
  std::size_t grey = 0;
  for (float v : lum.data) grey += (v > 0.25f && v < 0.75f);
  const double greyFraction = double(grey) / double(lum.size());
  if (greyFraction > kMaxGreyFraction) {
    char buf[64];
    std::snprintf(buf, sizeof buf, "%.1f %%", 100.0 * greyFraction);
    throw StructureImageError(name + ": not a binary structure (" + buf +
                              " of the pixels are mid-grey); expected black background and white foreground, "
                              "or make one with 'spt structure make'");
  }
  Binary b = binaryFromLuminance(lum);
  std::size_t fg = 0;
  for (uint8_t v : b.data) fg += v;
  if (fg == 0) throw StructureImageError(name + ": the structure has no foreground (no white pixel)");
  if (fg == b.size()) throw StructureImageError(name + ": the structure has no background (no black pixel)");
  return b;
}

Binary loadBinaryStructure(const fs::path& path) {
  int alpha = -1;
  const io::Image image = readInputImage(path, &alpha);
  return binaryStructureFromImage(image, path.string(), alpha);
}

ExemplarStructure analyzeExemplarStructure(const Binary& structure, const ExemplarGuidanceOptions& options) {
  ExemplarStructure a;
  a.result = exemplarGuidance(structure, options);
  std::size_t fg = 0;
  for (uint8_t v : a.result.structure.data) fg += v ? 1 : 0;
  a.foregroundFraction = a.result.structure.size() ? double(fg) / double(a.result.structure.size()) : 0.0;
  return a;
}

uint64_t fnv1a64(std::span<const uint8_t> bytes, uint64_t h) {
  for (uint8_t b : bytes) {
    h ^= b;
    h *= 0x100000001b3ull;
  }
  return h;
}

std::string optionsKey(const ExemplarGuidanceOptions& o) {
  char buf[256];
  std::snprintf(buf, sizeof buf, "v%u range=%.9g power=%.9g majority=%d seed=%u labels=%d minBox=%d margin=%d bigBox=%d erode=%d",
                kAnalysisFormatVersion, double(o.codeRange), double(o.codePower), int(o.majority), o.labels.seed,
                o.labels.nLabels, o.labels.filter.minBox, o.labels.filter.borderMargin, o.labels.filter.bigBox,
                int(o.labels.erode));
  return buf;
}

std::string analysisKey(std::span<const uint8_t> fileBytes, const ExemplarGuidanceOptions& options) {
  const std::string opt = optionsKey(options);
  uint64_t h = fnv1a64(fileBytes);
  h = fnv1a64(std::span<const uint8_t>(reinterpret_cast<const uint8_t*>(opt.data()), opt.size()), h);
  char buf[17];
  std::snprintf(buf, sizeof buf, "%016llx", static_cast<unsigned long long>(h));
  return buf;
}

// ---- on-disk form ----------------------------------------------------------------------------
namespace {
constexpr char kMagic[8] = {'S', 'P', 'T', 'S', 'T', 'R', 'C', '\n'};

struct Writer {
  std::string out;
  template <class T>
  void put(const T& v) { out.append(reinterpret_cast<const char*>(&v), sizeof(T)); }
  template <class T>
  void array(const std::vector<T>& v) { out.append(reinterpret_cast<const char*>(v.data()), v.size() * sizeof(T)); }
};

struct Reader {
  const std::string& in;
  std::size_t pos = 0;
  bool ok = true;
  template <class T>
  T get() {
    T v{};
    if (pos + sizeof(T) > in.size()) { ok = false; return v; }
    std::memcpy(&v, in.data() + pos, sizeof(T));
    pos += sizeof(T);
    return v;
  }
  template <class T>
  void array(std::vector<T>& v, std::size_t n) {
    if (!ok || n > (in.size() - pos) / sizeof(T)) { ok = false; return; }
    v.resize(n);
    std::memcpy(v.data(), in.data() + pos, n * sizeof(T));
    pos += n * sizeof(T);
  }
};
}  // namespace

void writeAnalysisFile(const fs::path& path, const ExemplarStructure& a) {
  const ExemplarGuidance& r = a.result;
  Writer w;
  w.out.append(kMagic, sizeof kMagic);
  w.put(kAnalysisFormatVersion);
  w.put(uint32_t(a.key.size()));
  w.out += a.key;
  w.put(int32_t(r.structure.width));
  w.put(int32_t(r.structure.height));
  w.put(a.foregroundFraction);
  w.put(int32_t(r.labels.nLabels));
  w.put(int32_t(r.labels.keptCount));
  w.put(uint32_t(r.labels.components.list.size()));
  w.array(r.structure.data);
  w.array(r.distance.data);
  w.array(r.labels.label.data);
  w.array(r.labels.components.id.data);
  for (const Component& c : r.labels.components.list)
    for (int v : {c.firstX, c.firstY, c.size, c.minX, c.minY, c.maxX, c.maxY}) w.put(int32_t(v));
  for (bool k : r.labels.kept) w.put(uint8_t(k));
  w.array(r.guidance.data);
  io::writeTextFile(path, w.out);
}

std::shared_ptr<ExemplarStructure> readAnalysisFile(const fs::path& path, const std::string& key) {
  std::error_code ec;
  if (!fs::is_regular_file(path, ec)) return nullptr;
  std::string bytes;
  try {
    bytes = io::readTextFile(path);
  } catch (const io::IoError&) {
    return nullptr;
  }
  if (bytes.size() < sizeof kMagic || std::memcmp(bytes.data(), kMagic, sizeof kMagic) != 0) return nullptr;
  Reader r{bytes, sizeof kMagic};
  if (r.get<uint32_t>() != kAnalysisFormatVersion) return nullptr;
  const uint32_t keyLen = r.get<uint32_t>();
  if (!r.ok || keyLen != key.size() || r.pos + keyLen > bytes.size() || bytes.compare(r.pos, keyLen, key) != 0)
    return nullptr;
  r.pos += keyLen;
  const int32_t W = r.get<int32_t>(), H = r.get<int32_t>();
  auto a = std::make_shared<ExemplarStructure>();
  a->key = key;
  a->foregroundFraction = r.get<double>();
  const int32_t nLabels = r.get<int32_t>(), kept = r.get<int32_t>();
  const uint32_t count = r.get<uint32_t>();
  if (!r.ok || W < 1 || H < 1 || uint64_t(W) * uint64_t(H) > kMaxPixels || count > uint64_t(W) * uint64_t(H))
    return nullptr;
  const std::size_t n = std::size_t(W) * std::size_t(H);
  ExemplarGuidance& g = a->result;
  g.structure = Binary(W, H);
  g.distance = Grid<float>(W, H);
  g.labels.label = Grid<uint32_t>(W, H);
  g.labels.components.id = Grid<int32_t>(W, H);
  g.guidance = Grid<GuidancePixel>(W, H);
  r.array(g.structure.data, n);
  r.array(g.distance.data, n);
  r.array(g.labels.label.data, n);
  r.array(g.labels.components.id.data, n);
  g.labels.nLabels = nLabels;
  g.labels.keptCount = kept;
  g.labels.components.list.resize(count);
  for (Component& c : g.labels.components.list) {
    c.firstX = r.get<int32_t>(), c.firstY = r.get<int32_t>(), c.size = r.get<int32_t>();
    c.minX = r.get<int32_t>(), c.minY = r.get<int32_t>(), c.maxX = r.get<int32_t>(), c.maxY = r.get<int32_t>();
  }
  g.labels.kept.resize(count);
  for (std::size_t k = 0; k < count; ++k) g.labels.kept[k] = r.get<uint8_t>() != 0;
  r.array(g.guidance.data, n);
  if (!r.ok || r.pos != bytes.size()) return nullptr;
  return a;
}

// ---- cache -----------------------------------------------------------------------------------
ExemplarStructureCache::ExemplarStructureCache(fs::path diskDir) : dir_(std::move(diskDir)) {}

fs::path ExemplarStructureCache::diskPath(const std::string& key) const { return dir_ / (key + ".sptstructure"); }

ExemplarStructureCache::Counters ExemplarStructureCache::counters() const {
  std::lock_guard lock(mutex_);
  return counters_;
}

std::shared_ptr<const ExemplarStructure> ExemplarStructureCache::analyze(const fs::path& file,
                                                                       const ExemplarGuidanceOptions& options) {
  const std::vector<uint8_t> bytes = readBytes(file);
  const std::string key = analysisKey(bytes, options);
  {
    std::lock_guard lock(mutex_);
    if (auto it = memory_.find(key); it != memory_.end()) {
      ++counters_.memoryHits;
      return it->second;
    }
  }
  std::shared_ptr<const ExemplarStructure> result;
  bool fromDisk = false;
  if (!dir_.empty()) {
    if (auto a = readAnalysisFile(diskPath(key), key)) {
      result = std::move(a);
      fromDisk = true;
    }
  }
  if (!result) {
    auto a = std::make_shared<ExemplarStructure>(analyzeExemplarStructure(loadBinaryStructure(file), options));
    a->key = key;
    if (!dir_.empty()) {
      std::error_code ec;
      fs::create_directories(dir_, ec);
      try {
        writeAnalysisFile(diskPath(key), *a);
      } catch (const io::IoError&) {
        // A cache that cannot be written is only slower.
      }
    }
    result = std::move(a);
  }
  std::lock_guard lock(mutex_);
  (fromDisk ? counters_.diskHits : counters_.misses)++;
  auto [it, inserted] = memory_.emplace(key, result);
  return it->second;
}

}  // namespace spt::structure
