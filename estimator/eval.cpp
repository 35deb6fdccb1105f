#include "estimator/eval.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <stdexcept>

#include "estimator/sampler.h"
#include "estimator/structure_batch.h"
#include "estimator/structure_distance.h"

namespace spt::estimator {
namespace {

enum : uint32_t { kQueryWindow = 1, kSelfWindow = 2, kRecordWindow = 3, kLevelStream = 200, kRandomStream = 201 };

// Renders (params, window, level) triples in batches; the binaries at each item's level.
std::vector<PackedImage> renderBinaries(StructureBatch& sb, const std::vector<StructureItem>& items,
                                        const std::vector<int>& levels, std::vector<DescriptorValue>* descriptors,
                                        const std::function<void(size_t)>& advanced) {
  std::vector<PackedImage> out(items.size());
  if (descriptors) descriptors->resize(items.size());
  const size_t B = size_t(sb.maxItems());
  std::vector<size_t> starts;
  for (size_t first = 0; first < items.size(); first += B) starts.push_back(first);
  size_t next = 0, collected = 0;
  auto collectOne = [&] {
    const size_t first = starts[collected++];
    const size_t n = std::min(B, items.size() - first);
    StructureResult r = sb.collect();
    for (size_t i = 0; i < n; ++i) {
      const size_t j = (i * size_t(sb.levels())) + size_t(levels[first + i]);
      out[first + i] = std::move(r.binaries[j]);
      if (descriptors) (*descriptors)[first + i] = r.descriptors[j];
    }
    if (advanced) advanced(n);
  };
  while (collected < starts.size()) {
    while (next < starts.size() && sb.pending() < 2) {
      const size_t first = starts[next++];
      const size_t n = std::min(B, items.size() - first);
      sb.submit(std::span(items.data() + first, n));
    }
    collectOne();
  }
  return out;
}

}  // namespace

EvalReport evaluate(vk::Context& ctx, const Database& db, const StructureIndex& index, const EvalOptions& o,
                    const std::function<void(uint64_t, uint64_t)>& progress) {
  if (o.queries < 1 || o.k < 1) throw std::invalid_argument("evaluate: queries and k must be positive");
  const uint64_t seed = db.header.seed;
  const int size = int(db.header.imageSize);
  const int L = int(db.header.levels);
  std::vector<float> levels(db.header.levelFractions, db.header.levelFractions + L);
  StructureBatch sb(ctx, db.design(), size, o.batch, levels, true, 2);
  const uint64_t total = uint64_t(o.queries) * uint64_t(o.k + 3);
  uint64_t done = 0;
  auto advanced = [&](size_t n) {
    done += n;
    if (progress) progress(done, total);
  };

  // Records of each level, for the random baseline.
  std::vector<std::vector<size_t>> byLevel(static_cast<size_t>(L));
  for (size_t i = 0; i < db.size(); ++i)
    if (!(db.flags(i) & kFlagDegenerate)) byLevel[size_t(db.level(i))].push_back(i);

  // 1. Queries and their self pairs.
  EvalReport rep;
  rep.queries = o.queries;
  rep.k = o.k;
  std::vector<StructureItem> items;
  std::vector<int> itemLevels;
  for (int q = 0; q < o.queries; ++q) {
    const uint64_t s = kHeldOutBase + uint64_t(q);
    const Sample smp = sampleAt(seed, s);
    EvalQuery eq;
    eq.sample = s;
    eq.level = int(sampleHash(seed, s, kLevelStream) % uint64_t(L));
    rep.perQuery.push_back(eq);
    for (uint32_t stream : {uint32_t(kQueryWindow), uint32_t(kSelfWindow)}) {
      items.push_back({smp.params, windowAt(seed, s, stream, size)});
      itemLevels.push_back(eq.level);
    }
  }
  std::vector<DescriptorValue> desc;
  const std::vector<PackedImage> qbin = renderBinaries(sb, items, itemLevels, &desc, advanced);
  std::vector<StructureStats> qstats(size_t(o.queries));
  double queryMs = 0;
  std::vector<StructureItem> recItems;
  std::vector<int> recLevels;
  for (int q = 0; q < o.queries; ++q) {
    EvalQuery& eq = rep.perQuery[size_t(q)];
    qstats[size_t(q)] = structureStats(qbin[size_t(2 * q)]);
    eq.self = structureDistance(qstats[size_t(q)], structureStats(qbin[size_t(2 * q + 1)]));
    const std::vector<float> v = index.vectorOf(desc[size_t(2 * q)].bytes.data());
    const auto t0 = std::chrono::steady_clock::now();
    const std::vector<IndexHit> hits = index.query(v.data(), o.k, o.checks);
    queryMs += std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
    const std::vector<IndexHit> ex = index.exact(v.data(), 1);
    eq.exactTop1 = !hits.empty() && !ex.empty() && hits[0].record == ex[0].record;
    for (const IndexHit& h : hits) {
      eq.records.push_back(h.record);
      eq.descriptorDistance.push_back(h.distance);
    }
    const auto& pool = byLevel[size_t(eq.level)];
    std::vector<size_t> toRender = eq.records;
    if (!pool.empty()) toRender.push_back(pool[size_t(sampleHash(seed, eq.sample, kRandomStream) % pool.size())]);
    for (size_t r : toRender) {
      const uint32_t s = db.sample(r);
      recItems.push_back({sampleAt(seed, s).params, windowAt(seed, s, kRecordWindow, size)});
      recLevels.push_back(db.level(r));
    }
  }
  rep.queryMs = queryMs / o.queries;
  // 2. The retrieved records (and the random one), elsewhere in the plane.
  const std::vector<PackedImage> rbin = renderBinaries(sb, recItems, recLevels, nullptr, advanced);
  size_t at = 0;
  std::vector<double> selfs;
  for (int q = 0; q < o.queries; ++q) {
    EvalQuery& eq = rep.perQuery[size_t(q)];
    for (size_t i = 0; i < eq.records.size(); ++i) eq.distance.push_back(structureDistance(qstats[size_t(q)], structureStats(rbin[at++])));
    if (!byLevel[size_t(eq.level)].empty()) eq.random = structureDistance(qstats[size_t(q)], structureStats(rbin[at++]));
    selfs.push_back(eq.self);
  }
  std::sort(selfs.begin(), selfs.end());
  rep.tau = selfs[std::min(selfs.size() - 1, size_t(std::ceil(0.9 * double(selfs.size()))) - 1)];
  rep.tauStrict = selfs[(selfs.size() - 1) / 2];
  int h1 = 0, h10 = 0, s1 = 0, s10 = 0, exact = 0;
  std::vector<double> top1s;
  for (const EvalQuery& eq : rep.perQuery) {
    if (!eq.distance.empty()) {
      const size_t n = std::min<size_t>(10, eq.distance.size());
      auto any = [&](double tau) {
        return std::any_of(eq.distance.begin(), eq.distance.begin() + std::ptrdiff_t(n), [&](double d) { return d <= tau; });
      };
      h1 += eq.distance[0] <= rep.tau;
      h10 += any(rep.tau);
      s1 += eq.distance[0] <= rep.tauStrict;
      s10 += any(rep.tauStrict);
      top1s.push_back(eq.distance[0]);
      rep.meanTop1 += eq.distance[0];
      rep.meanBestOfK += *std::min_element(eq.distance.begin(), eq.distance.end());
    }
    rep.meanSelf += eq.self;
    rep.meanRandom += eq.random;
    exact += eq.exactTop1;
  }
  const double n = o.queries;
  rep.top1 = h1 / n;
  rep.top10 = h10 / n;
  rep.top1Strict = s1 / n;
  rep.top10Strict = s10 / n;
  std::sort(top1s.begin(), top1s.end());
  rep.medianTop1 = top1s.empty() ? 0.0 : top1s[(top1s.size() - 1) / 2];
  rep.meanTop1 /= n;
  rep.meanBestOfK /= n;
  rep.meanSelf /= n;
  rep.meanRandom /= n;
  rep.exactTop1Rate = exact / n;
  return rep;
}

}  // namespace spt::estimator
