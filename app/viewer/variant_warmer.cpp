#include "app/viewer/variant_warmer.h"

#include <cstdio>
#include <memory>

#include "engine/pptbf/pptbf_pass.h"
#include "engine/vk/sequence.h"

namespace spt::viewer {

VariantWarmer::VariantWarmer(vk::Context& ctx, vk::ContextOptions computeOptions)
    : ctx_(ctx), options_(std::move(computeOptions)) {
  options_.makeSurface = nullptr;
  options_.instanceExtensions.clear();
  options_.deviceExtensions.clear();
  thread_ = std::thread([this] { worker(); });
}

VariantWarmer::~VariantWarmer() {
  {
    std::lock_guard<std::mutex> lock(mutex_);
    stop_ = true;
  }
  wake_.notify_all();
  thread_.join();
}

VariantWarmer::VariantKey VariantWarmer::variantKey(const pptbf::Params& p) {
  // What the specialization constants and the pre-passes depend on (engine/pptbf/variant.h):
  // the tiling, the cellular window (blend ≠ 0), the mixture, the window shape, both norms = 2,
  // frequency 0 or not, the kernel counts (the point cache's layout) and the window arity.
  return {p.tilingType(), p.windowBlend() != 0.0f, p.featureMixture(), p.windowShape(),
          p.windowNorm() == 2.0f && p.featureNorm() == 2.0f, p.featureFrequency() != 0,
          p.featureMinKernels(), p.featureMaxKernels(), p.windowArity()};
}

bool VariantWarmer::ready(const pptbf::Params& params) {
  std::lock_guard<std::mutex> lock(mutex_);
  return ready_.count(variantKey(params)) > 0;
}

void VariantWarmer::request(const pptbf::Params& params) {
  std::lock_guard<std::mutex> lock(mutex_);
  const pptbf::Params& ref = pending_ ? *pending_ : last_ ? *last_ : params;
  if ((pending_ || last_) && sameVariants(ref, params)) return;
  if (!pending_ && !last_) {
    last_ = params;  // the first set: the viewer's own pass compiles it (first view)
    ready_.insert(variantKey(params));
    return;
  }
  if (ready_.count(variantKey(params))) return;
  pending_ = params;
  wake_.notify_one();
}

void VariantWarmer::warmGeneral(const pptbf::Params& params) {
  std::lock_guard<std::mutex> lock(mutex_);
  if (generalRequested_) return;
  generalRequested_ = true;
  general_ = params;
  wake_.notify_one();
}

bool VariantWarmer::generalRequested() {
  std::lock_guard<std::mutex> lock(mutex_);
  return generalRequested_;
}

bool VariantWarmer::busy() {
  std::lock_guard<std::mutex> lock(mutex_);
  return running_ || pending_.has_value();
}

int VariantWarmer::warmUps() {
  std::lock_guard<std::mutex> lock(mutex_);
  return done_;
}

void VariantWarmer::worker() {
  std::unique_ptr<vk::Context> jit;  // made at the first warm-up, on this thread
  for (;;) {
    pptbf::Params p;
    std::optional<pptbf::Params> general;
    {
      std::unique_lock<std::mutex> lock(mutex_);
      wake_.wait(lock, [&] { return stop_ || pending_.has_value() || general_.has_value(); });
      if (stop_) break;
      running_ = true;
      if (general_) {
        general = general_;
        general_.reset();
      } else {
        p = *pending_;
        pending_.reset();
      }
    }
    if (general) {
      try {
        pptbf::PptbfPass pass(ctx_, 1, 1);
        pass.setVariants(pptbf::PptbfPass::Variants::General);
        pass.setParams(*general);
        ctx_.submit([&](vk::Sequence& seq) { pass.record(seq, pptbf::Window{0, 0, 1, 1, 1}); });
      } catch (const std::exception& e) {
        std::fprintf(stderr, "spt view: warning: warming the general PPTBF shader failed: %s\n", e.what());
      }
      std::lock_guard<std::mutex> lock(mutex_);
      running_ = false;
      continue;
    }
    try {
      if (!jit) jit = std::make_unique<vk::Context>(options_);
      {
        pptbf::PptbfPass pass(*jit, 1, 1);
        pass.setParams(p);
        jit->submit([&](vk::Sequence& seq) { pass.recordWarmUp(seq); });
      }
      // The pipelines in the viewer's context too (creating one costs 0.2 s and more on
      // lavapipe, on whichever thread makes it: here, not in a frame).
      {
        pptbf::PptbfPass pass(ctx_, 1, 1);
        pass.setParams(p);
        vk::Sequence seq(ctx_);
        pass.recordWarmUp(seq);  // creates the pipelines in the viewer's context; never submitted
      }
    } catch (const std::exception& e) {
      std::fprintf(stderr, "spt view: warning: background compile of the PPTBF variants failed: %s\n", e.what());
    }
    std::lock_guard<std::mutex> lock(mutex_);
    running_ = false;
    last_ = p;
    ready_.insert(variantKey(p));
    ++done_;
  }
  jit.reset();
}

}  // namespace spt::viewer
