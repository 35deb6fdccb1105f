// Submissions in flight (engine/vk/sequence.h): two sequences recorded against the same
// PptbfPass with different parameters and submitted together each get their own parameters, with
// the validation layer's synchronization checks on; resources retired while a sequence may use
// them outlive it; host state of a pass commits only when its recording is submitted; timestamps
// are read only when reading does not wait for later work.
#include <gtest/gtest.h>

#include <cstring>

#include "engine/pptbf/field_renderer.h"
#include "engine/pptbf/pptbf_pass.h"
#include "engine/structure/structure_pipeline.h"
#include "engine/vk/buffer.h"
#include "engine/vk/context.h"
#include "engine/vk/sequence.h"
#include "engine/vk/timestamp_backlog.h"
#include "support/gpu_env.h"
#include "support/pptbf_fixtures.h"

using namespace spt;

namespace {

// A context of its own with synchronization validation (hazards inside and between submissions).
vk::Context& syncContext() {
  static std::unique_ptr<vk::Context> ctx = [] {
    vk::ContextOptions o = vk::ContextOptions::fromEnvironment();
    o.validation = true;
    o.synchronizationValidation = true;
    return std::make_unique<vk::Context>(o);
  }();
  return *ctx;
}

std::vector<float> read(const vk::Buffer& b, size_t n) {
  std::vector<float> v(n);
  std::memcpy(v.data(), b.mapped(), n * sizeof(float));
  return v;
}

pptbf::Params preset(const char* name) {
  for (const auto& f : test::presetFiles())
    if (f.name == name) return pptbf::loadParams(f.params);
  ADD_FAILURE() << "no preset " << name;
  return {};
}

}  // namespace

TEST(Sequences, TwoInFlightOnOnePassKeepTheirOwnParameters) {
  vk::Context& ctx = syncContext();
  const uint32_t errors0 = ctx.validationErrorCount();
  const pptbf::Params a = preset("cells/stones_seg_scrop"), b = preset("lines/phasor_seg_scrop");
  const pptbf::Window w{-37.0, 512.0, 0.75, 96, 64};
  const size_t n = size_t(w.width) * w.height;
  // One at a time (the reference).
  pptbf::FieldRenderer renderer(ctx);
  const std::vector<float> aAlone = renderer.render(a, w, false).value;
  const std::vector<float> bAlone = renderer.render(b, w, false).value;
  ASSERT_NE(aAlone, bAlone);

  pptbf::PptbfPass pass(ctx, w.width, w.height);
  vk::Buffer outA(ctx, n * sizeof(float), vk::MemoryUse::Readback), outB(ctx, n * sizeof(float), vk::MemoryUse::Readback);
  vk::Sequence first(ctx), second(ctx);
  pass.setParams(a);
  pass.record(first, w);
  vk::recordCopy(first, pass.field(), outA, n * sizeof(float));
  vk::transferBarrier(first);
  pass.setParams(b);  // after recording `first`, before it runs: must not reach it
  pass.record(second, w);
  vk::recordCopy(second, pass.field(), outB, n * sizeof(float));
  vk::transferBarrier(second);
  first.submit();
  second.submit();
  EXPECT_FALSE(first.finished());
  second.wait();
  first.wait();
  EXPECT_TRUE(first.poll() && second.poll());
  EXPECT_EQ(read(outA, n), aAlone);
  EXPECT_EQ(read(outB, n), bAlone);
  EXPECT_EQ(ctx.validationErrorCount(), errors0) << "validation (synchronization) errors";
}

TEST(Sequences, RetiredResourcesLiveUntilTheSequencesThatMayUseThemFinish) {
  vk::Context& ctx = syncContext();
  const uint32_t errors0 = ctx.validationErrorCount();
  ctx.collectRetired();
  const size_t before = ctx.retiredCount();
  {
    vk::Buffer src(ctx, 1 << 20, vk::MemoryUse::Upload), dst(ctx, 1 << 20, vk::MemoryUse::Readback);
    std::memset(src.mapped(), 7, 1 << 20);
    vk::Sequence seq(ctx);
    vk::recordCopy(seq, src, dst, 1 << 20);
    vk::transferBarrier(seq);
    seq.submit();
    // Both buffers are handed over while the copy may still run: kept, not destroyed.
    ctx.retire(std::move(src));
    auto keep = std::make_shared<vk::Buffer>(std::move(dst));
    ctx.retire(keep);
    EXPECT_EQ(ctx.retiredCount(), before + 2);
    seq.wait();
    EXPECT_EQ(static_cast<const uint8_t*>(keep->mapped())[12345], 7);
  }
  ctx.collectRetired();  // every sequence finished: freed
  EXPECT_EQ(ctx.retiredCount(), 0u);
  // With no sequence alive a retired resource goes at once.
  ctx.retire(vk::Buffer(ctx, 64));
  EXPECT_EQ(ctx.retiredCount(), 0u);
  EXPECT_EQ(ctx.validationErrorCount(), errors0);
}

TEST(Sequences, TrackedStateCommitsOnSubmitOnly) {
  vk::Context& ctx = test::gpu();
  vk::TrackedState<int> state;
  EXPECT_EQ(state.assumed(), nullptr);
  {
    vk::Sequence discarded(ctx);
    state.recorded(discarded, 1, false);
    EXPECT_EQ(state.assumed(), nullptr);  // a recording is unsubmitted: nothing may be assumed
  }  // destroyed unsubmitted: nothing committed
  EXPECT_EQ(state.assumed(), nullptr);
  EXPECT_EQ(state.unsubmitted(), 0);
  {
    vk::Sequence s(ctx);
    state.recorded(s, 2, false);
    s.submit();
    ASSERT_NE(state.assumed(), nullptr);
    EXPECT_EQ(*state.assumed(), 2);
  }
  // A recording that relied on the committed state, submitted after a later one: refused.
  vk::Sequence relies(ctx), later(ctx);
  state.recorded(relies, 3, true);
  state.recorded(later, 4, false);
  later.submit();
  EXPECT_THROW(relies.submit(), std::logic_error);
  test::expectNoValidationErrors();
}

// StructurePipeline commits what its buffers hold when the sequence is submitted: a discarded
// recording leaves the next record() to run every pass again.
TEST(Sequences, StructurePipelineStateFollowsSubmissions) {
  vk::Context& ctx = test::gpu();
  const pptbf::Params p = preset("cells/stones_seg_scrop");
  const pptbf::Window w{0, 0, 1, 64, 48};
  const structure::JfaConfig config{};
  const int pad = structure::jfaPadding(config);
  pptbf::PptbfPass pass(ctx, w.width + 2 * pad, w.height + 2 * pad);
  pass.setParams(p);
  structure::StructurePipeline pipe(ctx, pass.field(), pass.label(), w.width, w.height, config);
  ctx.submit([&](vk::Sequence& s) { pass.record(s, pipe.pptbfWindow(w)); });
  pptbf::FieldRenderer r(ctx);
  const structure::StructureThreshold t(r.render(p, structure::referenceStatisticsWindow(), false).value, p.threshold);
  structure::StructureSettings s = structure::makeSettings(t, 0.05, 1.0f, 4);
  {
    vk::Sequence seq(ctx);
    EXPECT_EQ(pipe.record(seq, s), unsigned(structure::StructurePipeline::kAll));
  }  // discarded
  EXPECT_EQ(pipe.pending(s), unsigned(structure::StructurePipeline::kAll));
  ctx.submit([&](vk::Sequence& seq) { pipe.record(seq, s); });
  EXPECT_EQ(pipe.pending(s), unsigned(structure::StructurePipeline::kNone));
  s.chi = 0.5f;
  EXPECT_EQ(pipe.pending(s), unsigned(structure::StructurePipeline::kGuidance));
  test::expectNoValidationErrors();
}

// The synchronization checks really run: a copy that reads what a fill wrote, with no barrier
// between them, is reported (so the tests above would see a missing barrier).
TEST(Sequences, SynchronizationValidationReportsAMissingBarrier) {
  vk::Context& ctx = syncContext();
  const uint32_t errors0 = ctx.validationErrorCount();
  vk::Buffer a(ctx, 4096), b(ctx, 4096);
  ctx.submit([&](vk::Sequence& s) {
    vkCmdFillBuffer(s, a.handle(), 0, 4096, 7u);
    vk::recordCopy(s, a, b, 4096);  // read-after-write hazard
  });
  EXPECT_GT(ctx.validationErrorCount(), errors0);
}

// Timestamps of a finished submission wait in the backlog while later work runs where reading
// them would block the host (lavapipe: every query read waits for the queue), and are read, in
// order, once the queue is idle. The later work is held on the device by an event the host sets.
TEST(Sequences, TimestampBacklogReadsOnlyWhenThatDoesNotWait) {
  vk::Context& ctx = syncContext();
  if (!ctx.hasTimestamps()) GTEST_SKIP() << "no device timestamps";
  const uint32_t errors0 = ctx.validationErrorCount();
  vk::TimestampBacklog<int> backlog(ctx, 2, 3);
  std::vector<int> read;
  auto drain = [&] { backlog.drain([&](const vk::Timestamps& ts, int id) {
    EXPECT_GE(ts.elapsedMs(0, 1), 0.0);
    read.push_back(id);
  }); };
  for (int id = 0; id < 5; ++id) {  // five finished submissions; the backlog keeps the last three
    std::unique_ptr<vk::Timestamps> ts = backlog.take();
    vk::Sequence seq(ctx);
    ts->reset(seq);
    ts->write(seq, 0);
    ts->write(seq, 1);
    seq.wait();
    backlog.add(std::move(ts), id);
  }
  EXPECT_EQ(backlog.dropped(), 2u);
  VkEventCreateInfo ei{VK_STRUCTURE_TYPE_EVENT_CREATE_INFO};
  VkEvent event = VK_NULL_HANDLE;
  ASSERT_EQ(vkCreateEvent(ctx.device(), &ei, nullptr, &event), VK_SUCCESS);
  {
    vk::Sequence held(ctx);
    vkCmdWaitEvents(held, 1, &event, VK_PIPELINE_STAGE_HOST_BIT, VK_PIPELINE_STAGE_TOP_OF_PIPE_BIT, 0, nullptr, 0,
                    nullptr, 0, nullptr);
    held.submit();
    EXPECT_FALSE(held.poll());
    EXPECT_FALSE(ctx.queueIdle());
    drain();
    if (ctx.queryReadIsFree()) {
      EXPECT_EQ(read, (std::vector<int>{2, 3, 4}));
    } else {
      EXPECT_TRUE(read.empty());  // reading would have waited for `held`, which waits for us
      EXPECT_EQ(backlog.pending(), 3u);
    }
    ASSERT_EQ(vkSetEvent(ctx.device(), event), VK_SUCCESS);
    held.wait();
  }
  EXPECT_TRUE(ctx.queueIdle());
  EXPECT_TRUE(ctx.queryReadIsFree());
  drain();
  EXPECT_EQ(read, (std::vector<int>{2, 3, 4}));
  EXPECT_EQ(backlog.pending(), 0u);
  vkDestroyEvent(ctx.device(), event, nullptr);
  EXPECT_EQ(ctx.validationErrorCount(), errors0);
}
