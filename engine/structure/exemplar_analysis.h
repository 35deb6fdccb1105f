#pragma once
// Exemplar side of the structure stage (docs/DESIGN.md §4): a binary structure image → the same
// encoding as the procedural side (exact signed distance clamped at codeRange, distance code,
// connected-component labels; guidance_reference.h, components.h), once per exemplar, cached.
//
// Accepted structure images (loadBinaryStructure): any size from kMinSide×kMinSide up to
// kMaxSide on a side and kMaxPixels in all; 8-bit grey, grey+alpha, RGB or RGBA; white =
// foreground. Luminance (structure_make.h) > 0.5 is foreground; alpha is ignored (the file is
// read with unassociated alpha, so transparent pixels keep their colour). Rejected, each with one
// line naming the file (StructureImageError, a std::invalid_argument):
//   * not 8-bit (16-bit or float files: a structure is a mask, not a photo; make one with
//     `spt structure make`);
//   * too small or too large;
//   * not binary: more than kMaxGreyFraction of the pixels with luminance in (0.25, 0.75)
//     (anti-aliased borders are tolerated, photos are not);
//   * alpha only: a single alpha channel, or colour channels that are constant while the alpha
//     channel is not (the mask was drawn in alpha; spt reads colour);
//   * no foreground or no background.
// Files that are missing, directories or not images fail in readInputImage (io::IoError).
//
// Analysis (analyzeExemplarStructure) = exemplarGuidance(): 3×3 majority filter, exact EDT signed
// distance clamped at codeRange (default 32 px, the JFA clamp of the procedural side), labels of
// the 8-connected components of the eroded structure with the size filter of spec §9.4 (box >
// 20×20 px and ≥ 4 px from every border, or > 100 px on either axis; components.h) and χ = 1.
//
// Cache (ExemplarStructureCache): key = 64-bit FNV-1a of the file's bytes, combined with the
// canonical text of the options and kAnalysisFormatVersion, as 16 hex digits. In memory for the
// object's life; with a directory, also on disk as <dir>/<key>.sptstructure (a small binary
// file, written atomically; a file that is unreadable, truncated or of another version or key is
// ignored and rewritten). The same content under another name hits; any byte or option changes
// the key.
#include <cstdint>
#include <filesystem>
#include <map>
#include <memory>
#include <mutex>
#include <span>
#include <stdexcept>
#include <string>

#include "engine/io/image_io.h"
#include "engine/structure/grid.h"
#include "engine/structure/guidance_reference.h"

namespace spt::structure {

class StructureImageError : public std::invalid_argument {
 public:
  using std::invalid_argument::invalid_argument;
};

inline constexpr int kMinSide = 8;
inline constexpr int kMaxSide = 16384;
inline constexpr uint64_t kMaxPixels = uint64_t(1) << 26;  // 8192²
inline constexpr double kMaxGreyFraction = 0.02;
inline constexpr uint32_t kAnalysisFormatVersion = 1;

// Reads an image like io::readImage (same errors, io::IoError; refused from the header when
// larger than maxPixels) but with UNASSOCIATED alpha, and reports which channel is alpha
// (-1: none; OIIO's reading of the file, e.g. the last of 2 or 4 PNG channels).
io::Image readInputImage(const std::filesystem::path& path, int* alphaChannel,
                         std::size_t maxPixels = std::size_t(kMaxPixels));

// Validates a decoded image (checks above; `name` goes into the messages) and binarizes it.
// alphaChannel < -1: guessed from the channel count (the last of 2 or 4).
Binary binaryStructureFromImage(const io::Image& image, const std::string& name, int alphaChannel = -2);
// Reads and validates a structure file.
Binary loadBinaryStructure(const std::filesystem::path& path);

// Shared checks for any input image (also `spt structure make`'s photos): too small, too large,
// too many channels, alpha only. Throws StructureImageError.
void checkImageShape(const io::Image& image, const std::string& name, int alphaChannel = -2);

struct ExemplarStructure {
  std::string key;          // cache key (16 hex digits)
  ExemplarGuidance result;  // structure (after the majority filter), distance, labels, guidance
  double foregroundFraction = 0.0;  // of result.structure
};

ExemplarStructure analyzeExemplarStructure(const Binary& structure, const ExemplarGuidanceOptions& options = {});

uint64_t fnv1a64(std::span<const uint8_t> bytes, uint64_t seed = 0xcbf29ce484222325ull);
std::string optionsKey(const ExemplarGuidanceOptions& options);  // canonical text
std::string analysisKey(std::span<const uint8_t> fileBytes, const ExemplarGuidanceOptions& options);

class ExemplarStructureCache {
 public:
  explicit ExemplarStructureCache(std::filesystem::path diskDir = {});

  // Reads the file's bytes, looks the key up (memory, then disk), else loads, validates and
  // analyzes it and stores the result. Thread-safe.
  std::shared_ptr<const ExemplarStructure> analyze(const std::filesystem::path& structureFile,
                                                  const ExemplarGuidanceOptions& options = {});

  struct Counters {
    int memoryHits = 0, diskHits = 0, misses = 0;
  };
  Counters counters() const;
  const std::filesystem::path& diskDir() const { return dir_; }
  std::filesystem::path diskPath(const std::string& key) const;  // <dir>/<key>.sptstructure

 private:
  std::filesystem::path dir_;
  mutable std::mutex mutex_;
  std::map<std::string, std::shared_ptr<const ExemplarStructure>> memory_;
  Counters counters_;
};

// The on-disk form (exposed for tests).
void writeAnalysisFile(const std::filesystem::path& path, const ExemplarStructure& analysis);
// Returns nullptr when the file is missing or not a valid analysis with that key.
std::shared_ptr<ExemplarStructure> readAnalysisFile(const std::filesystem::path& path, const std::string& key);

}  // namespace spt::structure
