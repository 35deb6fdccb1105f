#include "engine/pptbf/warm_up.h"

#include <atomic>
#include <chrono>
#include <map>
#include <mutex>
#include <thread>
#include <vector>

#include "engine/pptbf/gpu_layout.h"
#include "engine/pptbf/pptbf_pass.h"
#include "engine/pptbf/transition_pass.h"
#include "engine/pptbf/variant.h"
#include "engine/vk/sequence.h"

namespace spt::pptbf {

WarmUpReport warmUpPrograms(const vk::ContextOptions& options, std::span<const Params> files, int threads,
                            const std::function<void(size_t, size_t)>& progress, bool sharedOnly) {
  const auto t0 = std::chrono::steady_clock::now();
  // One representative file per pair of specialized variants (in place, cache-only), the pair
  // recordWarmUp compiles (files alike but for their border sector count are two groups).
  std::map<std::pair<uint32_t, uint32_t>, size_t> groups;
  for (size_t i = 0; i < files.size(); ++i) {
    const gpu::Uniforms u = gpu::makeUniforms(files[i]);
    groups.emplace(std::make_pair(inPlaceVariantFor(u).key(), cacheOnlyVariantFor(u).key()), i);
  }
  std::vector<size_t> reps;
  for (const auto& [key, i] : groups) reps.push_back(i);
  if (sharedOnly && !reps.empty()) reps.resize(1);
  // One more job: the transition shader (TransitionPass), shared by every pair of files.
  threads = std::max(1, std::min<int>(threads, int(reps.size()) + 1));
  std::atomic<bool> transitionTaken{false};
  std::atomic<size_t> next{0}, done{0};
  std::mutex progressMutex;
  std::exception_ptr failure;
  std::mutex failureMutex;
  auto worker = [&](int id) {
    try {
      vk::Context ctx(options);  // its own queue: lavapipe compiles on the queue's thread
      if (id == threads - 1 && !files.empty() && !transitionTaken.exchange(true)) {
        // The side stages' general programs (a pair whose specialized variants never ran here
        // renders with them): cache-only with and without the border cache (a band of one t, a
        // map), in place, the pre-passes of a band of one t per side, and the compose pass; with
        // a cellular file whose borders are cached.
        size_t cellular = 0;
        for (size_t i = 0; i < files.size(); ++i) {
          const gpu::Uniforms u = gpu::makeUniforms(files[i]);
          if (u.wblend != 0.0f && borderSectorCount(u) <= kMaxBorderSectors) {
            cellular = i;
            break;
          }
        }
        TransitionPass tp(ctx, 8, 8);
        tp.setParams(files[cellular], files[cellular]);
        std::vector<float> varying(64);
        for (size_t i = 0; i < varying.size(); ++i) varying[i] = 0.1f + 0.8f * float(i) / 64.0f;
        for (const std::vector<float>& t : {std::vector<float>(64, 0.5f), varying})
          for (bool cache : {true, false}) {
            tp.setSideOptions(cache, true, PptbfPass::Variants::General);
            vk::Sequence seq(ctx);
            tp.record(seq, Window{0.0, 0.0, 1.0, 8, 8}, t);
            seq.submit();
            seq.wait();
          }
      }
      PptbfPass pass(ctx, 16, 16);
      bool first = true;
      for (size_t k; (k = next.fetch_add(1)) < reps.size();) {
        pass.setParams(files[reps[k]]);
        vk::Sequence seq(ctx);
        pass.recordWarmUp(seq, !sharedOnly, id == 0 && first);  // the shared pipelines once
        first = false;
        seq.submit();
        seq.wait();
        const size_t d = ++done;
        if (progress) {
          std::lock_guard<std::mutex> lock(progressMutex);
          progress(d, reps.size());
        }
      }
    } catch (...) {
      std::lock_guard<std::mutex> lock(failureMutex);
      if (!failure) failure = std::current_exception();
    }
  };
  std::vector<std::thread> pool;
  for (int t = 1; t < threads; ++t) pool.emplace_back(worker, t);
  worker(0);
  for (auto& t : pool) t.join();
  if (failure) std::rethrow_exception(failure);
  WarmUpReport r;
  r.files = files.size();
  r.variants = sharedOnly ? 0 : reps.size();
  r.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  return r;
}

}  // namespace spt::pptbf
