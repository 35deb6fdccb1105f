#pragma once
// VariantWarmer: live edits of the PPTBF's integer parameters without a stall. An edit that
// selects a specialized pipeline variant never compiled here makes PptbfPass fall back to the
// general shader (same pixels, no JIT: the engine's Variants::Specialized rule), and this worker
// compiles the new variants in the background:
//   1. on a second, compute-only Vulkan context (on lavapipe: its own queue thread) a PptbfPass
//      records and submits recordWarmUp(): every variant of the file is JIT-compiled there and
//      Mesa's shader disk cache keeps the machine code;
//   2. on the viewer's context (thread-safe pipeline creation) a PptbfPass records recordWarmUp()
//      into a sequence that is discarded: the pipelines now exist in that context.
// Meanwhile the viewer's pass runs the general shader (its code built once per session, when idle:
// StructureTiles::warmGeneralShader); once ready() and nobody interacts it goes back to the
// specialized variants (on lavapipe their first dispatch still builds code from Mesa's cache).
// One warm-up at a time; edits that come meanwhile are coalesced into the next one.
#include <condition_variable>
#include <mutex>
#include <optional>
#include <set>
#include <tuple>
#include <thread>

#include "engine/pptbf/params.h"
#include "engine/vk/context.h"

namespace spt::viewer {

class VariantWarmer {
 public:
  VariantWarmer(vk::Context& ctx, vk::ContextOptions computeOptions);
  ~VariantWarmer();
  VariantWarmer(const VariantWarmer&) = delete;
  VariantWarmer& operator=(const VariantWarmer&) = delete;
  // Asks for the variants of `params` (ignored when they select the same variants as the last).
  void request(const pptbf::Params& params);
  // The pipelines `params` selects exist in the viewer's context (made by its first view or by a
  // finished warm-up): its pass can use the specialized variants without creating any.
  bool ready(const pptbf::Params& params);
  // Once per session: the general shader made (on this thread) and dispatched once on the viewer's
  // queue, so that fallbacks to it never build its code in a frame.
  void warmGeneral(const pptbf::Params& params);
  bool generalRequested();
  bool busy();
  int warmUps();  // finished warm-ups (tests, stats)

 private:
  using VariantKey = std::tuple<int, bool, int, int, bool, bool, int, int, float>;
  static VariantKey variantKey(const pptbf::Params& p);
  static bool sameVariants(const pptbf::Params& a, const pptbf::Params& b) { return variantKey(a) == variantKey(b); }
  void worker();
  vk::Context& ctx_;
  vk::ContextOptions options_;
  std::mutex mutex_;
  std::condition_variable wake_;
  std::optional<pptbf::Params> pending_, last_;
  std::set<VariantKey> ready_;
  std::optional<pptbf::Params> general_;
  bool generalRequested_ = false;
  bool running_ = false, stop_ = false;
  int done_ = 0;
  std::thread thread_;
};

}  // namespace spt::viewer
