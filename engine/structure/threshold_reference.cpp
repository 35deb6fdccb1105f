#include "engine/structure/threshold_reference.h"

#include <bit>
#include <cstdint>
#include <limits>

namespace spt::structure {
namespace {

// Order-preserving map of finite floats to integers (−0 and +0 share the key of +0).
int64_t key(float f) {
  const int32_t b = std::bit_cast<int32_t>(f);
  return b >= 0 ? int64_t(b) : -int64_t(b & 0x7FFFFFFF);
}
float fromKey(int64_t k) {
  return k >= 0 ? std::bit_cast<float>(int32_t(k)) : std::bit_cast<float>(int32_t(-k) | int32_t(0x80000000));
}

}  // namespace

float rawThreshold(const pptbf::ThresholdStats& stats) {
  const float lowest = std::numeric_limits<float>::lowest(), highest = std::numeric_limits<float>::max();
  if (pptbf::binaryAt(lowest, stats)) return -std::numeric_limits<float>::infinity();
  if (!pptbf::binaryAt(highest, stats)) return highest;
  int64_t lo = key(lowest), hi = key(highest);  // binaryAt(lo) false, binaryAt(hi) true
  while (hi - lo > 1) {
    const int64_t mid = lo + (hi - lo) / 2;
    (pptbf::binaryAt(fromKey(mid), stats) ? hi : lo) = mid;
  }
  return fromKey(lo);
}

}  // namespace spt::structure
