#include "estimator/query.h"

#include <algorithm>
#include <map>
#include <stdexcept>

#include "estimator/descriptor_pass.h"
#include "estimator/sampler.h"

namespace spt::estimator {

PackedImage binaryFromImage(const io::Image& im) {
  if (im.width < 1 || im.height < 1) throw std::invalid_argument("empty image");
  std::vector<uint8_t> px(size_t(im.width) * im.height);
  for (int y = 0; y < im.height; ++y)
    for (int x = 0; x < im.width; ++x) {
      float v;
      if (im.channels >= 3) v = 0.2126f * im.at(x, y, 0) + 0.7152f * im.at(x, y, 1) + 0.0722f * im.at(x, y, 2);
      else v = im.at(x, y, 0);
      px[size_t(im.height - 1 - y) * im.width + x] = v > 0.5f ? 1 : 0;  // file row 0 = top
    }
  return packBinary(px, im.width, im.height);
}

PackedImage downsampleBinary(const PackedImage& im, int f) {
  if (f == 1) return im;
  const int w = im.width / f, h = im.height / f;
  if (w < 1 || h < 1) throw std::invalid_argument("downsampleBinary: factor larger than the image");
  std::vector<uint8_t> px(size_t(w) * h);
  for (int y = 0; y < h; ++y)
    for (int x = 0; x < w; ++x) {
      int n = 0;
      for (int j = 0; j < f; ++j)
        for (int i = 0; i < f; ++i) n += im.at(x * f + i, y * f + j);
      px[size_t(y) * w + x] = 2 * n > f * f ? 1 : 0;
    }
  return packBinary(px, w, h);
}

std::vector<int> queryFactors(int width, int height) {
  std::vector<int> f = {1};
  for (int k = 2; std::min(width, height) / k >= kMinQuerySide; k *= 2) f.push_back(k);
  return f;
}

Match matchFor(const Database& db, size_t record, double distance, int factor) {
  Match m;
  m.record = record;
  m.sample = db.sample(record);
  m.level = db.level(record);
  m.levelFraction = db.levelFraction(record);
  m.distance = distance;
  m.factor = factor;
  m.scale = 1.0 / factor;
  const Sample s = sampleAt(db.header.seed, m.sample);
  m.params = s.params;
  m.params.threshold = m.levelFraction;
  m.window = s.window;
  m.window.width = m.window.height = int(db.header.imageSize);
  return m;
}

std::vector<Match> queryStructure(vk::Context& ctx, const Database& db, const StructureIndex& index,
                                  const PackedImage& structure, const QueryOptions& o) {
  const std::vector<int> factors = o.factors.empty() ? queryFactors(structure.width, structure.height) : o.factors;
  std::vector<PackedImage> images;
  for (int f : factors) images.push_back(downsampleBinary(structure, f));
  const std::vector<DescriptorValue> desc = describeOnDevice(ctx, db.design(), int(db.header.imageSize), images);
  std::map<size_t, Match> best;
  for (size_t i = 0; i < factors.size(); ++i) {
    const std::vector<float> v = index.vectorOf(desc[i].bytes.data());
    for (const IndexHit& h : index.query(v.data(), o.k, o.checks)) {
      auto it = best.find(h.record);
      if (it == best.end() || h.distance < it->second.distance) {
        Match m = matchFor(db, h.record, h.distance, factors[i]);
        m.queryCoverage = desc[i].coverage();
        best[h.record] = m;
      }
    }
  }
  std::vector<Match> out;
  for (auto& [r, m] : best) out.push_back(m);
  std::sort(out.begin(), out.end(), [](const Match& a, const Match& b) {
    return a.distance != b.distance ? a.distance < b.distance : a.record < b.record;
  });
  if (int(out.size()) > o.k) out.resize(size_t(o.k));
  return out;
}

}  // namespace spt::estimator
