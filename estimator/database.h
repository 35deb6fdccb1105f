#pragma once
// The structure database file (docs/estimator.md, "File format"): a versioned binary format,
//   header (kHeaderBytes, little-endian): magic "SPTDB\r\n\x1a", format version, header size,
//     sampler version, descriptor id and bytes, image size, levels and their foreground
//     fractions, record size, seed, the database's sample count N, this file's sample range
//     [first, end) (a shard's; [0, N) for a whole database), record count, the device it was
//     rendered on;
//   records (recordBytes each): u32 sample index, u8 threshold level, u8 flags, descriptor bytes;
//   trailer: "SPTDBEND", CRC-32 (zlib) of every byte before it.
// Parameters are not stored: the sampler regenerates them from the sample index (versioned), so a
// record is 6 + descriptor bytes and the file stays small (150k samples: < 64 MB).
// Records are ordered by (sample, level): 3 per sample. Every file is written atomically.
#include <cstdint>
#include <filesystem>
#include <span>
#include <stdexcept>
#include <string>
#include <vector>

#include "estimator/descriptor.h"

namespace spt::estimator {

inline constexpr uint32_t kDbFormatVersion = 1;
inline constexpr size_t kHeaderBytes = 192;
inline constexpr size_t kTrailerBytes = 12;
inline constexpr size_t kDeviceChars = 96;

// Record flags.
inline constexpr uint8_t kFlagDegenerate = 1;  // coverage < 1 % or > 99 %: left out of the index

// A bad database file: one line naming the file and the problem (exit code 2).
class DbError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

struct DbHeader {
  uint32_t formatVersion = kDbFormatVersion;
  uint32_t samplerVersion = 0;
  uint32_t descriptorId = 0;
  uint32_t descriptorBytes = 0;
  uint32_t imageSize = 0;
  uint32_t levels = 0;
  float levelFractions[4] = {0, 0, 0, 0};
  uint64_t seed = 0;
  uint64_t sampleCount = 0;   // N: the whole database's samples
  uint64_t firstSample = 0;   // this file's range [firstSample, endSample)
  uint64_t endSample = 0;
  uint64_t recordCount = 0;
  std::string device;         // the Vulkan device (driver description) it was rendered on

  uint32_t recordBytes() const { return 6 + descriptorBytes; }
  bool whole() const { return firstSample == 0 && endSample == sampleCount; }
  // Equal in everything but the sample range, record count and device.
  bool compatible(const DbHeader& o) const;
  std::vector<uint8_t> encode() const;  // kHeaderBytes
  // The command that rebuilds this database (for version-mismatch messages).
  std::string rebuildCommand(const std::filesystem::path& out) const;
};

// Parses and checks a header (magic, version, sizes); `file` names it in errors.
DbHeader decodeHeader(std::span<const uint8_t> bytes, const std::string& file);

class Database {
 public:
  // Reads and checks a whole file: size, trailer, CRC, header, versions (this spt's sampler and a
  // known descriptor), record order. Throws DbError.
  static Database load(const std::filesystem::path& path);
  // Writes atomically (temp + rename).
  void save(const std::filesystem::path& path) const;

  DbHeader header;
  std::vector<uint8_t> records;  // recordCount · recordBytes
  uint32_t fileCrc = 0;          // the trailer's CRC (an index names the database by it)

  size_t size() const { return size_t(header.recordCount); }
  uint32_t sample(size_t i) const;
  int level(size_t i) const;
  uint8_t flags(size_t i) const;
  const uint8_t* descriptor(size_t i) const;
  const DescriptorDesign& design() const;
  float levelFraction(size_t i) const { return header.levelFractions[level(i)]; }
};

uint32_t crc32Of(std::span<const uint8_t> bytes, uint32_t crc = 0);

// Writes header + records + trailer atomically.
void writeDatabaseFile(const std::filesystem::path& path, const DbHeader& header, std::span<const uint8_t> records);

// `spt db merge`: shards whose sample ranges tile [0, N) → one database, byte-identical to the
// single-process build. Throws DbError (gaps, overlaps, incompatible shards). Returns warnings
// (shards rendered on different devices: the header's device becomes kMixedDevices).
inline constexpr const char* kMixedDevices = "(mixed devices)";
std::vector<std::string> mergeShards(const std::vector<std::filesystem::path>& shards, const std::filesystem::path& out);

// `spt db head`: the database of the first `count` samples of a whole database `in` (1 <= count <=
// its N), written atomically to `out`: byte-identical to `spt db build --count <count>` with the
// same seed and descriptor on the same device (a record depends only on its sample index), without
// rendering anything. Throws DbError (a shard, count out of range).
void headDatabase(const std::filesystem::path& in, uint64_t count, const std::filesystem::path& out);

}  // namespace spt::estimator
