#include "estimator/index.h"

#include <flann/algorithms/dist.h>
#include <flann/algorithms/kdtree_index.h>
#include <flann/util/random.h>

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <cstring>

#include "engine/io/atomic_file.h"

namespace spt::estimator {
namespace {

using Tree = flann::KDTreeIndex<flann::L2<float>>;
constexpr char kIndexMagic[8] = {'S', 'P', 'T', 'I', 'D', 'X', '\r', '\n'};
constexpr uint32_t kIndexVersion = 1;

struct IndexHeader {
  char magic[8];
  uint32_t version, dim, trees, seed;
  uint64_t rows, dbRecords;
  uint32_t dbCrc, pad;
};
static_assert(sizeof(IndexHeader) == 48);

[[noreturn]] void fail(const std::filesystem::path& p, const std::string& what) {
  throw DbError(p.string() + ": " + what);
}

}  // namespace

struct StructureIndex::Impl {
  std::unique_ptr<Tree> tree;
};

StructureIndex::StructureIndex() : impl_(std::make_unique<Impl>()) {}
StructureIndex::~StructureIndex() = default;
StructureIndex::StructureIndex(StructureIndex&&) noexcept = default;
StructureIndex& StructureIndex::operator=(StructureIndex&&) noexcept = default;

std::filesystem::path StructureIndex::pathFor(const std::filesystem::path& db) {
  std::filesystem::path p = db;
  p += ".flann";
  return p;
}

std::vector<float> StructureIndex::vectorOf(const uint8_t* descriptor) const {
  std::vector<float> v(static_cast<size_t>(dim_));
  design_->toIndexSpace(descriptor, v.data());
  return v;
}

namespace {
void fillRows(const Database& db, std::vector<uint32_t>& records, std::vector<float>& data, int& dim) {
  const DescriptorDesign& d = db.design();
  dim = d.bytes();
  records.clear();
  for (size_t i = 0; i < db.size(); ++i)
    if (!(db.flags(i) & kFlagDegenerate)) records.push_back(uint32_t(i));
  data.assign(records.size() * size_t(dim), 0.0f);
  for (size_t r = 0; r < records.size(); ++r) d.toIndexSpace(db.descriptor(records[r]), &data[r * size_t(dim)]);
}
}  // namespace

StructureIndex StructureIndex::build(const Database& db, int trees, unsigned seed) {
  StructureIndex ix;
  ix.design_ = &db.design();
  ix.trees_ = trees;
  ix.seed_ = seed;
  ix.dbCrc_ = db.fileCrc;
  fillRows(db, ix.records_, ix.data_, ix.dim_);
  if (ix.records_.empty()) throw DbError("the database has no usable record to index");
  flann::Matrix<float> m(ix.data_.data(), ix.records_.size(), size_t(ix.dim_));
  flann::seed_random(seed);
  ix.impl_->tree = std::make_unique<Tree>(m, flann::KDTreeIndexParams(trees));
  ix.impl_->tree->buildIndex();
  return ix;
}

void StructureIndex::save(const std::filesystem::path& path) const {
  IndexHeader h{};
  std::memcpy(h.magic, kIndexMagic, 8);
  h.version = kIndexVersion;
  h.dim = uint32_t(dim_);
  h.trees = uint32_t(trees_);
  h.seed = seed_;
  h.rows = records_.size();
  h.dbRecords = 0;
  h.dbCrc = dbCrc_;
  io::writeAtomically(path, [&](const std::filesystem::path& tmp) {
    FILE* f = std::fopen(tmp.c_str(), "wb");
    if (!f) throw io::IoError(tmp.string() + ": cannot be written");
    std::fwrite(&h, sizeof h, 1, f);
    impl_->tree->saveIndex(f);
    const bool ok = std::fflush(f) == 0 && !std::ferror(f);
    std::fclose(f);
    if (!ok) throw io::IoError(path.string() + ": write failed (disk full?)");
  });
}

StructureIndex StructureIndex::load(const Database& db, const std::filesystem::path& dbPath,
                                    const std::filesystem::path& indexPath) {
  const std::filesystem::path path = indexPath.empty() ? pathFor(dbPath) : indexPath;
  FILE* f = std::fopen(path.c_str(), "rb");
  if (!f) fail(path, "no index beside the database (make it with `spt db index " + dbPath.string() + "`)");
  IndexHeader h{};
  StructureIndex ix;
  try {
    if (std::fread(&h, sizeof h, 1, f) != 1 || std::memcmp(h.magic, kIndexMagic, 8) != 0)
      fail(path, "not an spt database index (rebuild it with `spt db index " + dbPath.string() + "`)");
    if (h.version != kIndexVersion)
      fail(path, "index version " + std::to_string(h.version) + ", this spt reads " + std::to_string(kIndexVersion) +
                     ": rebuild it with `spt db index " + dbPath.string() + "`");
    if (h.dbCrc != db.fileCrc)
      fail(path, "made for another version of " + dbPath.string() + ": rebuild it with `spt db index " +
                     dbPath.string() + "`");
    ix.design_ = &db.design();
    ix.trees_ = int(h.trees);
    ix.seed_ = h.seed;
    ix.dbCrc_ = db.fileCrc;
    fillRows(db, ix.records_, ix.data_, ix.dim_);
    if (h.rows != ix.records_.size() || h.dim != uint32_t(ix.dim_)) fail(path, "corrupt index (sizes)");
    flann::Matrix<float> m(ix.data_.data(), ix.records_.size(), size_t(ix.dim_));
    ix.impl_->tree = std::make_unique<Tree>(m, flann::KDTreeIndexParams(int(h.trees)));
    ix.impl_->tree->loadIndex(f);
  } catch (const flann::FLANNException& e) {
    std::fclose(f);
    fail(path, std::string("corrupt index (") + e.what() + "): rebuild it with `spt db index " + dbPath.string() + "`");
  } catch (...) {
    std::fclose(f);
    throw;
  }
  std::fclose(f);
  return ix;
}

std::filesystem::path StructureIndex::cachedIndexPath(const Database& db) {
  std::filesystem::path base;
  if (const char* x = std::getenv("XDG_CACHE_HOME"); x && *x) base = std::filesystem::path(x) / "spt";
  else if (const char* h = std::getenv("HOME"); h && *h) base = std::filesystem::path(h) / ".cache" / "spt";
  else return {};
  char name[64];
  std::snprintf(name, sizeof name, "index-%08x.flann", db.fileCrc);
  return base / "db" / name;
}

StructureIndex StructureIndex::loadOrBuild(const Database& db, const std::filesystem::path& dbPath, bool quiet) {
  std::error_code ec;
  if (std::filesystem::exists(pathFor(dbPath), ec)) return load(db, dbPath);
  const std::filesystem::path cached = cachedIndexPath(db);
  if (!cached.empty() && std::filesystem::exists(cached, ec)) {
    try {
      return load(db, dbPath, cached);
    } catch (const DbError&) {
      // A stale or damaged cache entry: rebuilt below.
    }
  }
  const auto t0 = std::chrono::steady_clock::now();
  StructureIndex ix = build(db);
  const double s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  bool saved = false;
  if (!cached.empty()) {
    try {
      std::filesystem::create_directories(cached.parent_path(), ec);
      ix.save(cached);
      saved = true;
    } catch (const std::exception&) {
      // A read-only cache folder: the index is rebuilt next time.
    }
  }
  if (!quiet)
    std::fprintf(stderr, "spt: no index beside %s: built one (%.1f s)%s\n", dbPath.c_str(), s,
                 saved ? (", kept in " + cached.string()).c_str() : "");
  return ix;
}

std::vector<IndexHit> StructureIndex::query(const float* vector, int k, int checks) const {
  k = std::min<int>(k, int(records_.size()));
  std::vector<size_t> idx(static_cast<size_t>(k));
  std::vector<float> dist(static_cast<size_t>(k));
  flann::Matrix<float> q(const_cast<float*>(vector), 1, size_t(dim_));
  flann::Matrix<size_t> mi(idx.data(), 1, size_t(k));
  flann::Matrix<float> md(dist.data(), 1, size_t(k));
  impl_->tree->knnSearch(q, mi, md, size_t(k), flann::SearchParams(checks));
  std::vector<IndexHit> hits;
  for (int i = 0; i < k; ++i)
    if (idx[size_t(i)] < records_.size()) hits.push_back({records_[idx[size_t(i)]], std::sqrt(dist[size_t(i)])});
  return hits;
}

std::vector<IndexHit> StructureIndex::exact(const float* vector, int k) const {
  std::vector<std::pair<float, uint32_t>> all(records_.size());
  for (size_t r = 0; r < records_.size(); ++r) {
    const float* row = &data_[r * size_t(dim_)];
    float s = 0;
    for (int i = 0; i < dim_; ++i) s += (row[i] - vector[i]) * (row[i] - vector[i]);
    all[r] = {s, records_[r]};
  }
  k = std::min<int>(k, int(all.size()));
  std::partial_sort(all.begin(), all.begin() + k, all.end());
  std::vector<IndexHit> hits;
  for (int i = 0; i < k; ++i) hits.push_back({all[size_t(i)].second, std::sqrt(all[size_t(i)].first)});
  return hits;
}

}  // namespace spt::estimator
