#include "engine/synthesis/guidance.h"

#include <algorithm>
#include <cmath>
#include <cstring>

#include "engine/structure/edt_reference.h"
#include "engine/structure/guidance_reference.h"
#include "engine/vk/context.h"
#include "engine/vk/sequence.h"

namespace spt::synthesis {

HostGuidanceFn downsampledGuidance(HostGuidanceFn finest) {
  return [finest](int level, const Rect& r, std::vector<glm::vec4>& out) {
    if (level == 0) return finest(0, r, out);
    const int f = 1 << level;
    std::vector<glm::vec4> fine;
    finest(0, Rect{r.x0 * f, r.y0 * f, r.w * f, r.h * f}, fine);
    out.assign(size_t(r.area()), glm::vec4(0.0f));
    const size_t fw = size_t(r.w) * f;
    for (int y = 0; y < r.h; ++y)
      for (int x = 0; x < r.w; ++x) {
        double sum = 0.0;
        float chi = 1.0f;
        for (int b = 0; b < f; ++b)
          for (int a = 0; a < f; ++a) {
            const glm::vec4& g = fine[(size_t(y) * f + b) * fw + size_t(x) * f + a];
            sum += g.x;
            chi = std::min(chi, g.z);
          }
        const glm::vec4& c = fine[(size_t(y) * f + f / 2) * fw + size_t(x) * f + f / 2];
        out[size_t(y) * r.w + x] = glm::vec4(float(sum / (double(f) * f)), c.y, chi, 0.0f);
      }
  };
}

void HostGuidance::record(vk::Sequence& seq, int level, const Rect& rect, vk::Buffer& dst) {
  std::vector<glm::vec4> values;
  fn_(level, rect, values);
  const size_t bytes = size_t(rect.area()) * sizeof(glm::vec4);
  if (values.size() * sizeof(glm::vec4) < bytes)
    throw std::runtime_error("synthesis: guidance source returned too few pixels");
  // A staging buffer of this sequence's own, kept until the device has finished it.
  auto staging = std::make_shared<vk::Buffer>(ctx_, bytes, vk::MemoryUse::Upload);
  std::memcpy(staging->mapped(), values.data(), bytes);
  vk::beforeTransferWrite(seq);
  vk::recordCopy(seq, *staging, dst, bytes);
  vk::transferBarrier(seq);
  seq.keep(std::move(staging));
}

float distanceCode(float d, const CodeParams& p) { return structure::signedDistanceCode(d, p.range, p.power); }

std::vector<glm::vec4> exemplarGuidanceFromBinary(const structure::Binary& b, const CodeParams& p) {
  const auto sd = structure::signedDistance(b, p.range);
  std::vector<glm::vec4> g(b.size());
  for (size_t i = 0; i < g.size(); ++i)
    g[i] = glm::vec4(distanceCode(sd.data[i], p), b.data[i] ? 1.0f : 0.0f, 0.0f, 0.0f);
  return g;
}

uint8_t tiledBinaryAt(const structure::Binary& b, int scale, int x, int y) {
  auto mirror = [](int v, int n) {
    const int m = v - 2 * n * floorDiv(v, 2 * n);  // [0, 2n)
    return m < n ? m : 2 * n - 1 - m;
  };
  return b(mirror(floorDiv(x, scale), b.width), mirror(floorDiv(y, scale), b.height));
}

HostGuidanceFn tiledBinaryGuidance(const structure::Binary& b, int scale, const CodeParams& p) {
  // One period (2w·s × 2h·s) padded by the code range on every side, so the clamped distance of a
  // periodic pixel is exact.
  const int pw = 2 * b.width * scale, ph = 2 * b.height * scale;
  const int pad = int(std::ceil(p.range)) + 1;
  structure::Binary big(pw + 2 * pad, ph + 2 * pad);
  for (int y = 0; y < big.height; ++y)
    for (int x = 0; x < big.width; ++x) big(x, y) = tiledBinaryAt(b, scale, x - pad, y - pad);
  const auto sd = structure::signedDistance(big, p.range);
  auto period = std::make_shared<std::vector<glm::vec4>>(size_t(pw) * ph);
  for (int y = 0; y < ph; ++y)
    for (int x = 0; x < pw; ++x) {
      const float d = sd(x + pad, y + pad);
      (*period)[size_t(y) * pw + x] = glm::vec4(distanceCode(d, p), big(x + pad, y + pad) ? 1.0f : 0.0f,
                                                std::abs(d) <= p.band ? 0.0f : p.chi, 0.0f);
    }
  HostGuidanceFn finest = [period, pw, ph](int, const Rect& r, std::vector<glm::vec4>& out) {
    out.resize(size_t(r.area()));
    for (int y = 0; y < r.h; ++y) {
      const int py = (r.y0 + y) - ph * floorDiv(r.y0 + y, ph);
      for (int x = 0; x < r.w; ++x) {
        const int px = (r.x0 + x) - pw * floorDiv(r.x0 + x, pw);
        out[size_t(y) * r.w + x] = (*period)[size_t(py) * pw + px];
      }
    }
  };
  return downsampledGuidance(finest);
}

}  // namespace spt::synthesis
