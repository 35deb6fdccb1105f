#include "estimator/database.h"

#include <zlib.h>

#include <algorithm>
#include <cstring>
#include <fstream>
#include <sstream>

#include "engine/io/atomic_file.h"
#include "estimator/sampler.h"

namespace spt::estimator {
namespace {

constexpr char kMagic[8] = {'S', 'P', 'T', 'D', 'B', '\r', '\n', '\x1a'};
constexpr char kTrailerMagic[8] = {'S', 'P', 'T', 'D', 'B', 'E', 'N', 'D'};

template <class T>
void put(std::vector<uint8_t>& b, size_t at, T v) {
  std::memcpy(&b[at], &v, sizeof v);  // the format is little-endian, as every machine spt runs on
}
template <class T>
T get(std::span<const uint8_t> b, size_t at) {
  T v;
  std::memcpy(&v, &b[at], sizeof v);
  return v;
}

[[noreturn]] void fail(const std::string& file, const std::string& what) { throw DbError(file + ": " + what); }

}  // namespace

uint32_t crc32Of(std::span<const uint8_t> bytes, uint32_t crc) {
  size_t done = 0;
  while (done < bytes.size()) {  // zlib's length is a uInt
    const size_t n = std::min<size_t>(bytes.size() - done, size_t(1) << 30);
    crc = uint32_t(::crc32(crc, bytes.data() + done, uInt(n)));
    done += n;
  }
  return crc;
}

bool DbHeader::compatible(const DbHeader& o) const {
  return formatVersion == o.formatVersion && samplerVersion == o.samplerVersion && descriptorId == o.descriptorId &&
         descriptorBytes == o.descriptorBytes && imageSize == o.imageSize && levels == o.levels &&
         std::memcmp(levelFractions, o.levelFractions, sizeof levelFractions) == 0 && seed == o.seed &&
         sampleCount == o.sampleCount;
}

std::vector<uint8_t> DbHeader::encode() const {
  std::vector<uint8_t> b(kHeaderBytes, 0);
  std::memcpy(b.data(), kMagic, 8);
  put<uint32_t>(b, 8, formatVersion);
  put<uint32_t>(b, 12, uint32_t(kHeaderBytes));
  put<uint32_t>(b, 16, samplerVersion);
  put<uint32_t>(b, 20, descriptorId);
  put<uint32_t>(b, 24, descriptorBytes);
  put<uint32_t>(b, 28, imageSize);
  put<uint32_t>(b, 32, levels);
  for (int i = 0; i < 4; ++i) put<float>(b, 36 + 4 * size_t(i), levelFractions[i]);
  put<uint32_t>(b, 52, recordBytes());
  put<uint64_t>(b, 56, seed);
  put<uint64_t>(b, 64, sampleCount);
  put<uint64_t>(b, 72, firstSample);
  put<uint64_t>(b, 80, endSample);
  put<uint64_t>(b, 88, recordCount);
  std::memcpy(&b[96], device.data(), std::min(device.size(), kDeviceChars - 1));
  return b;
}

std::string DbHeader::rebuildCommand(const std::filesystem::path& out) const {
  std::string name = "?";
  for (DescriptorId id : allDescriptors())
    if (uint32_t(id) == descriptorId) name = descriptorDesign(id).name;
  if (name == "?") name = descriptorDesign(kDefaultDescriptor).name;
  std::ostringstream s;
  s << "spt db build --count " << sampleCount << " --seed " << seed << " --descriptor " << name << " --out "
    << out.string();
  return s.str();
}

DbHeader decodeHeader(std::span<const uint8_t> b, const std::string& file) {
  if (b.size() < kHeaderBytes) fail(file, "truncated: " + std::to_string(b.size()) + " bytes, shorter than the header");
  if (std::memcmp(b.data(), kMagic, 8) != 0) fail(file, "not an spt structure database (bad magic)");
  DbHeader h;
  h.formatVersion = get<uint32_t>(b, 8);
  if (h.formatVersion != kDbFormatVersion)
    fail(file, "database format version " + std::to_string(h.formatVersion) + ", this spt reads version " +
                   std::to_string(kDbFormatVersion) + ": rebuild it with `spt db build --count N --out " + file + "`");
  if (get<uint32_t>(b, 12) != kHeaderBytes) fail(file, "corrupt header (header size)");
  h.samplerVersion = get<uint32_t>(b, 16);
  h.descriptorId = get<uint32_t>(b, 20);
  h.descriptorBytes = get<uint32_t>(b, 24);
  h.imageSize = get<uint32_t>(b, 28);
  h.levels = get<uint32_t>(b, 32);
  for (int i = 0; i < 4; ++i) h.levelFractions[i] = get<float>(b, 36 + 4 * size_t(i));
  if (get<uint32_t>(b, 52) != h.recordBytes()) fail(file, "corrupt header (record size)");
  h.seed = get<uint64_t>(b, 56);
  h.sampleCount = get<uint64_t>(b, 64);
  h.firstSample = get<uint64_t>(b, 72);
  h.endSample = get<uint64_t>(b, 80);
  h.recordCount = get<uint64_t>(b, 88);
  const char* dev = reinterpret_cast<const char*>(&b[96]);
  h.device.assign(dev, strnlen(dev, kDeviceChars));
  if (h.levels < 1 || h.levels > 4 || h.descriptorBytes > 4096 || h.firstSample > h.endSample ||
      h.endSample > h.sampleCount || h.endSample > (uint64_t(1) << 32))
    fail(file, "corrupt header (field ranges)");
  return h;
}

Database Database::load(const std::filesystem::path& path) {
  const std::string file = path.string();
  std::error_code ec;
  if (!std::filesystem::exists(path, ec)) fail(file, "no such database (build one with `spt db build --count N --out " + file + "`)");
  if (std::filesystem::is_directory(path, ec)) fail(file, "is a directory, not a database file");
  std::ifstream in(path, std::ios::binary);
  if (!in) fail(file, "cannot be read");
  std::vector<uint8_t> bytes((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  if (in.bad()) fail(file, "read error");
  Database db;
  db.header = decodeHeader(bytes, file);
  const DbHeader& h = db.header;
  const uint64_t expected = kHeaderBytes + h.recordCount * h.recordBytes() + kTrailerBytes;
  if (bytes.size() != expected)
    fail(file, std::string(bytes.size() < expected ? "truncated" : "too long") + ": " + std::to_string(bytes.size()) +
                   " bytes, the header says " + std::to_string(expected) + " (" + std::to_string(h.recordCount) +
                   " records of " + std::to_string(h.recordBytes()) + " bytes)");
  const size_t t = bytes.size() - kTrailerBytes;
  if (std::memcmp(&bytes[t], kTrailerMagic, 8) != 0) fail(file, "corrupt (no end marker)");
  const uint32_t stored = get<uint32_t>(bytes, t + 8);
  if (crc32Of(std::span(bytes.data(), t)) != stored) fail(file, "corrupt: checksum mismatch (CRC-32)");
  if (h.samplerVersion != kSamplerVersion)
    fail(file, "built with sampler version " + std::to_string(h.samplerVersion) + ", this spt has version " +
                   std::to_string(kSamplerVersion) + " (its parameters would not match): rebuild it with `" +
                   h.rebuildCommand(path) + "`");
  bool known = false;
  for (DescriptorId id : allDescriptors())
    if (uint32_t(id) == h.descriptorId && descriptorDesign(id).bytes() == int(h.descriptorBytes)) known = true;
  if (!known)
    fail(file, "descriptor id " + std::to_string(h.descriptorId) + " with " + std::to_string(h.descriptorBytes) +
                   " bytes is not one this spt computes: rebuild it with `" + h.rebuildCommand(path) + "`");
  db.records.assign(bytes.begin() + kHeaderBytes, bytes.begin() + std::ptrdiff_t(t));
  db.fileCrc = stored;
  // Records: (sample, level) strictly increasing, samples within the file's range.
  for (size_t i = 0; i < db.size(); ++i) {
    const uint32_t s = db.sample(i);
    const int l = db.level(i);
    if (s < h.firstSample || s >= h.endSample || l >= int(h.levels))
      fail(file, "corrupt record " + std::to_string(i) + " (sample " + std::to_string(s) + ", level " +
                     std::to_string(l) + ")");
    if (i > 0 && (uint64_t(db.sample(i - 1)) << 8 | uint64_t(db.level(i - 1))) >= (uint64_t(s) << 8 | uint64_t(l)))
      fail(file, "corrupt: records out of order at " + std::to_string(i));
  }
  return db;
}

void Database::save(const std::filesystem::path& path) const { writeDatabaseFile(path, header, records); }

uint32_t Database::sample(size_t i) const {
  uint32_t v;
  std::memcpy(&v, &records[i * header.recordBytes()], 4);
  return v;
}
int Database::level(size_t i) const { return records[i * header.recordBytes() + 4]; }
uint8_t Database::flags(size_t i) const { return records[i * header.recordBytes() + 5]; }
const uint8_t* Database::descriptor(size_t i) const { return &records[i * header.recordBytes() + 6]; }
const DescriptorDesign& Database::design() const { return descriptorDesign(DescriptorId(header.descriptorId)); }

void writeDatabaseFile(const std::filesystem::path& path, const DbHeader& header, std::span<const uint8_t> records) {
  if (records.size() != header.recordCount * header.recordBytes())
    throw std::logic_error("writeDatabaseFile: record bytes do not match the header");
  const std::vector<uint8_t> head = header.encode();
  uint32_t crc = crc32Of(head);
  crc = crc32Of(records, crc);
  std::vector<uint8_t> trailer(kTrailerBytes);
  std::memcpy(trailer.data(), kTrailerMagic, 8);
  std::memcpy(&trailer[8], &crc, 4);
  io::writeAtomically(path, [&](const std::filesystem::path& tmp) {
    std::ofstream o(tmp, std::ios::binary | std::ios::trunc);
    o.write(reinterpret_cast<const char*>(head.data()), std::streamsize(head.size()));
    o.write(reinterpret_cast<const char*>(records.data()), std::streamsize(records.size()));
    o.write(reinterpret_cast<const char*>(trailer.data()), std::streamsize(trailer.size()));
    o.flush();
    if (!o) throw io::IoError(path.string() + ": write failed (disk full?)");
  });
}

std::vector<std::string> mergeShards(const std::vector<std::filesystem::path>& shards, const std::filesystem::path& out) {
  std::vector<std::string> warnings;
  if (shards.empty()) throw DbError("spt db merge: no shard files given");
  std::vector<Database> dbs;
  for (const auto& s : shards) dbs.push_back(Database::load(s));
  std::vector<size_t> order(dbs.size());
  for (size_t i = 0; i < order.size(); ++i) order[i] = i;
  std::sort(order.begin(), order.end(), [&](size_t a, size_t b) { return dbs[a].header.firstSample < dbs[b].header.firstSample; });
  DbHeader h = dbs[order[0]].header;
  uint64_t next = 0;
  std::vector<uint8_t> records;
  for (size_t k : order) {
    const DbHeader& s = dbs[k].header;
    const std::string file = shards[k].string();
    if (!s.compatible(h))
      fail(file, "is not a shard of the same database as " + shards[order[0]].string() +
                     " (count, seed, sampler, descriptor or levels differ)");
    if (s.firstSample != next)
      fail(file, s.firstSample > next ? "leaves samples " + std::to_string(next) + ".." + std::to_string(s.firstSample - 1) +
                                            " uncovered (a shard is missing)"
                                      : "overlaps another shard at sample " + std::to_string(s.firstSample));
    if (s.device != h.device && h.device != kMixedDevices) {
      warnings.push_back(file + " was rendered on '" + s.device + "', " + shards[order[0]].string() + " on '" +
                         h.device + "': the merged database is not reproducible on one device");
      h.device = kMixedDevices;
    }
    next = s.endSample;
    records.insert(records.end(), dbs[k].records.begin(), dbs[k].records.end());
  }
  if (next != h.sampleCount)
    fail(shards[order.back()].string(), "the shards end at sample " + std::to_string(next) + " of " +
                                            std::to_string(h.sampleCount) + " (a shard is missing)");
  h.firstSample = 0;
  h.endSample = h.sampleCount;
  h.recordCount = records.size() / h.recordBytes();
  writeDatabaseFile(out, h, records);
  return warnings;
}

void headDatabase(const std::filesystem::path& in, uint64_t count, const std::filesystem::path& out) {
  const Database db = Database::load(in);
  const DbHeader& src = db.header;
  if (!src.whole())
    fail(in.string(), "is a shard (samples " + std::to_string(src.firstSample) + ".." + std::to_string(src.endSample) +
                          " of " + std::to_string(src.sampleCount) + "): merge the shards first (spt db merge)");
  if (count < 1 || count > src.sampleCount)
    throw DbError("--count " + std::to_string(count) + ": must be in 1.." + std::to_string(src.sampleCount) + " (the samples of " +
                  in.string() + ")");
  size_t n = 0;  // records are ordered by sample: the first n have sample < count
  while (n < db.size() && db.sample(n) < count) ++n;
  DbHeader h = src;
  h.sampleCount = h.endSample = count;
  h.recordCount = n;
  writeDatabaseFile(out, h, std::span(db.records.data(), n * h.recordBytes()));
}

}  // namespace spt::estimator
