#include "estimator/builder.h"

#include <fcntl.h>
#include <sys/file.h>
#include <unistd.h>

#include <cerrno>
#include <chrono>
#include <cstring>
#include <stdexcept>
#include <vector>

#include "engine/io/atomic_file.h"
#include "engine/vk/context.h"
#include "estimator/structure_batch.h"

namespace spt::estimator {
namespace {

constexpr uint32_t kChunkMagic = 0x4b4e4843;  // "CHNK"
constexpr size_t kChunkHead = 16;              // magic, samples, first sample
constexpr size_t kChunkTail = 4;               // CRC-32 of head + records

[[noreturn]] void ioFail(const std::filesystem::path& p, const std::string& what) {
  throw io::IoError(p.string() + ": " + what + " (" + std::strerror(errno) + ")");
}

// The partial file: a header, then chunks. Open for appending, locked against a second writer.
class Partial {
 public:
  Partial(const std::filesystem::path& path) : path_(path) {
    fd_ = ::open(path.c_str(), O_RDWR | O_CREAT | O_CLOEXEC, 0644);
    if (fd_ < 0) ioFail(path, "cannot open the checkpoint file");
    if (::flock(fd_, LOCK_EX | LOCK_NB) != 0)
      throw DbError(path.string() + ": another spt db build is writing this database");
  }
  ~Partial() {
    if (fd_ >= 0) ::close(fd_);
  }
  std::vector<uint8_t> readAll() const {
    std::vector<uint8_t> b;
    const off_t n = ::lseek(fd_, 0, SEEK_END);
    if (n < 0) ioFail(path_, "seek");
    b.resize(size_t(n));
    size_t got = 0;
    while (got < b.size()) {
      const ssize_t r = ::pread(fd_, b.data() + got, b.size() - got, off_t(got));
      if (r <= 0) ioFail(path_, "read");
      got += size_t(r);
    }
    return b;
  }
  void truncate(size_t size) {
    if (::ftruncate(fd_, off_t(size)) != 0) ioFail(path_, "truncate");
    size_ = size;
  }
  void append(const std::vector<uint8_t>& bytes) {
    size_t done = 0;
    while (done < bytes.size()) {
      const ssize_t w = ::pwrite(fd_, bytes.data() + done, bytes.size() - done, off_t(size_ + done));
      if (w < 0) {
        if (errno == EINTR) continue;
        ioFail(path_, "write");
      }
      done += size_t(w);
    }
    size_ += bytes.size();
    if (::fdatasync(fd_) != 0) ioFail(path_, "fdatasync");
  }

 private:
  std::filesystem::path path_;
  int fd_ = -1;
  size_t size_ = 0;
};

std::vector<uint8_t> chunkBytes(uint64_t first, uint32_t samples, const std::vector<uint8_t>& records) {
  std::vector<uint8_t> b(kChunkHead + records.size() + kChunkTail);
  std::memcpy(&b[0], &kChunkMagic, 4);
  std::memcpy(&b[4], &samples, 4);
  std::memcpy(&b[8], &first, 8);
  std::memcpy(&b[kChunkHead], records.data(), records.size());
  const uint32_t crc = crc32Of(std::span(b.data(), kChunkHead + records.size()));
  std::memcpy(&b[kChunkHead + records.size()], &crc, 4);
  return b;
}

std::string describeHeader(const DbHeader& h) {
  return "count " + std::to_string(h.sampleCount) + ", samples " + std::to_string(h.firstSample) + ".." +
         std::to_string(h.endSample) + ", seed " + std::to_string(h.seed) + ", descriptor " +
         std::to_string(h.descriptorId) + ", sampler v" + std::to_string(h.samplerVersion) + ", image " +
         std::to_string(h.imageSize);
}

}  // namespace

std::pair<uint64_t, uint64_t> shardRange(uint64_t count, uint32_t shard, uint32_t shards) {
  if (shards == 0 || shard >= shards) throw std::invalid_argument("shardRange: shard outside 0..K-1");
  const auto at = [&](uint64_t i) { return uint64_t((unsigned __int128)count * i / shards); };
  return {at(shard), at(shard + 1)};
}

std::filesystem::path partialPath(const std::filesystem::path& out) {
  std::filesystem::path p = out;
  p += ".partial";
  return p;
}

DbHeader expectedHeader(const BuildOptions& o) {
  DbHeader h;
  h.samplerVersion = kSamplerVersion;
  h.descriptorId = uint32_t(o.descriptor);
  h.descriptorBytes = uint32_t(descriptorDesign(o.descriptor).bytes());
  h.imageSize = uint32_t(o.imageSize);
  h.levels = kLevelCount;
  for (int l = 0; l < kLevelCount; ++l) h.levelFractions[l] = kLevels[l];
  h.seed = o.seed;
  h.sampleCount = o.count;
  const auto [first, end] = shardRange(o.count, o.shard, o.shards);
  h.firstSample = first;
  h.endSample = end;
  return h;
}

BuildReport buildDatabase(vk::Context& ctx, const BuildOptions& o,
                          const std::function<void(uint64_t, uint64_t)>& progress) {
  if (o.count == 0 || o.count > (uint64_t(1) << 32)) throw std::invalid_argument("--count: must be in 1..2^32");
  if (o.batch < 1) throw std::invalid_argument("--batch: must be at least 1");
  DbHeader h = expectedHeader(o);
  h.device = ctx.driverDescription();
  const DescriptorDesign& design = descriptorDesign(o.descriptor);
  const uint32_t recordBytes = h.recordBytes();
  const size_t sampleBytes = size_t(recordBytes) * kLevelCount;
  BuildReport report;
  report.first = h.firstSample;
  report.end = h.endSample;
  const std::filesystem::path partial = partialPath(o.out);

  // Already complete (e.g. killed between the final rename and removing the partial)?
  std::error_code ec;
  if (std::filesystem::exists(o.out, ec) && !std::filesystem::exists(partial, ec)) {
    try {
      const Database done = Database::load(o.out);
      DbHeader want = h;
      want.recordCount = done.header.recordCount;
      want.device = done.header.device;
      if (done.header.encode() == want.encode()) {
        report.upToDate = true;
        report.records = done.size();
        if (progress) progress(h.endSample - h.firstSample, h.endSample - h.firstSample);
        return report;
      }
    } catch (const DbError&) {
      // Not this database: rebuilt below.
    }
  }

  io::checkWritable(o.out);
  Partial file(partial);
  std::vector<uint8_t> records;
  uint64_t next = h.firstSample;
  {
    const std::vector<uint8_t> bytes = file.readAll();
    if (bytes.empty()) {
      file.append(h.encode());
    } else {
      DbHeader found;
      try {
        found = decodeHeader(bytes, partial.string());
      } catch (const DbError& e) {
        throw DbError(std::string(e.what()) + "; delete it to start over");
      }
      if (found.encode() != h.encode())
        throw DbError(partial.string() + ": a checkpoint of another build (" + describeHeader(found) + ", device '" +
                      found.device + "'); this one is " + describeHeader(h) + " on '" + h.device +
                      "': run that build again, or delete the file to start over");
      // Keep the valid chunks in order; drop a torn or corrupt tail.
      size_t at = kHeaderBytes;
      while (at + kChunkHead <= bytes.size()) {
        uint32_t magic, samples;
        uint64_t first;
        std::memcpy(&magic, &bytes[at], 4);
        std::memcpy(&samples, &bytes[at + 4], 4);
        std::memcpy(&first, &bytes[at + 8], 8);
        if (magic != kChunkMagic || first != next || samples == 0 || next + samples > h.endSample) break;
        const size_t len = size_t(samples) * sampleBytes;
        if (at + kChunkHead + len + kChunkTail > bytes.size()) break;
        uint32_t crc;
        std::memcpy(&crc, &bytes[at + kChunkHead + len], 4);
        if (crc32Of(std::span(&bytes[at], kChunkHead + len)) != crc) break;
        records.insert(records.end(), bytes.begin() + std::ptrdiff_t(at + kChunkHead),
                       bytes.begin() + std::ptrdiff_t(at + kChunkHead + len));
        next += samples;
        at += kChunkHead + len + kChunkTail;
      }
      file.truncate(at);
      report.resumedAt = next - h.firstSample;
    }
  }

  const uint64_t total = h.endSample - h.firstSample;
  if (progress) progress(next - h.firstSample, total);
  const auto t0 = std::chrono::steady_clock::now();
  if (next < h.endSample) {
    const bool specialized = o.variants == BuildOptions::Variants::Specialized ||
                             (o.variants == BuildOptions::Variants::Auto && !ctx.isSoftware() &&
                              h.endSample - h.firstSample >= kSpecializeFrom);
    StructureBatch sb(ctx, design, o.imageSize, o.batch, std::vector<float>(kLevels, kLevels + kLevelCount), false, 2,
                      specialized ? pptbf::PptbfPass::Variants::SpecializedAlways : pptbf::PptbfPass::Variants::General);
    std::deque<std::pair<uint64_t, uint32_t>> inFlight;  // (first sample, samples)
    uint64_t submitted = next;
    std::vector<StructureItem> items;
    while (next < h.endSample) {
      while (sb.pending() < 2 && submitted < h.endSample) {
        const uint32_t n = uint32_t(std::min<uint64_t>(uint64_t(o.batch), h.endSample - submitted));
        items.clear();
        for (uint32_t i = 0; i < n; ++i) {
          const Sample s = sampleAt(o.seed, submitted + i);
          pptbf::Window w = s.window;
          w.width = w.height = o.imageSize;
          items.push_back({s.params, w});
        }
        sb.submit(items);
        inFlight.push_back({submitted, n});
        submitted += n;
      }
      const StructureResult r = sb.collect();
      report.pptbfMs += r.pptbfMs;
      report.statsMs += r.statsMs;
      report.descriptorMs += r.descriptorMs;
      const auto [first, n] = inFlight.front();
      inFlight.pop_front();
      std::vector<uint8_t> chunk(size_t(n) * sampleBytes);
      for (uint32_t i = 0; i < n; ++i)
        for (int l = 0; l < kLevelCount; ++l) {
          const DescriptorValue& d = r.descriptors[size_t(i) * kLevelCount + size_t(l)];
          uint8_t* rec = &chunk[(size_t(i) * kLevelCount + size_t(l)) * recordBytes];
          const uint32_t sample = uint32_t(first + i);
          std::memcpy(rec, &sample, 4);
          rec[4] = uint8_t(l);
          const double c = d.coverage();
          rec[5] = (c < 0.01 || c > 0.99) ? kFlagDegenerate : 0;
          std::memcpy(rec + 6, d.bytes.data(), d.bytes.size());
        }
      file.append(chunkBytes(first, n, chunk));
      records.insert(records.end(), chunk.begin(), chunk.end());
      next = first + n;
      report.rendered += n;
      if (progress) progress(next - h.firstSample, total);
    }
  }
  report.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  h.recordCount = records.size() / recordBytes;
  writeDatabaseFile(o.out, h, records);
  std::filesystem::remove(partial, ec);
  report.records = h.recordCount;
  for (size_t i = 0; i < report.records; ++i) report.degenerate += (records[i * recordBytes + 5] & kFlagDegenerate) ? 1 : 0;
  return report;
}

}  // namespace spt::estimator
