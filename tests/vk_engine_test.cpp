// Engine smoke tests: device choice, buffers, a compute dispatch with push and specialization
// constants, timestamps, pipeline cache persistence, all under the validation layer.
#include <gtest/gtest.h>

#include <bit>
#include <cstdlib>
#include <filesystem>
#include <latch>
#include <thread>
#include <span>
#include <vector>

#include "engine/vk/buffer.h"
#include "engine/vk/pipeline.h"
#include "engine/vk/spirv_specialize.h"
#include "engine/vk/timestamps.h"
#include "shaders/spirv_registry.h"
#include "support/gpu_env.h"

using namespace spt;

TEST(VkEngine, DispatchScalesBufferWithPushAndSpecConstants) {
  vk::Context& ctx = test::gpu();
  const uint32_t n = 1000;
  std::vector<float> host(n);
  for (uint32_t i = 0; i < n; ++i) host[i] = float(i);
  vk::Buffer data(ctx, n * sizeof(float));
  vk::upload(ctx, data, host.data(), n * sizeof(float));

  vk::ComputePipeline pipe(ctx, "scale_buffer", {VK_DESCRIPTOR_TYPE_STORAGE_BUFFER}, 8,
                           {std::bit_cast<uint32_t>(0.5f)});
  VkDescriptorSet set = pipe.makeSet({&data});
  struct { uint32_t count; float factor; } push{n, 3.0f};
  vk::Timestamps ts(ctx, 2);
  ctx.submit([&](vk::Sequence& cmd) {
    ts.reset(cmd);
    ts.write(cmd, 0);
    pipe.dispatch(cmd, set, &push, vk::groupsFor(n, 64));
    vk::computeBarrier(cmd);
    ts.write(cmd, 1);
  });
  std::vector<float> out(n);
  vk::download(ctx, data, out.data(), n * sizeof(float));
  for (uint32_t i = 0; i < n; ++i) ASSERT_EQ(out[i], float(i) * 3.0f + 0.5f) << i;
  if (ts.supported()) {
    EXPECT_GE(ts.elapsedMs(0, 1), 0.0);
  }
  test::expectNoValidationErrors();
}

// Pipelines with the same shader, bindings, push size and specialization share one compiled
// program (a JIT compile each on lavapipe); a different specialization is its own program, and
// each pipeline still computes with its own constant and its own descriptor sets.
TEST(VkEngine, PipelinesShareCompiledPrograms) {
  vk::Context& ctx = test::gpu();
  const std::vector<VkDescriptorType> b{VK_DESCRIPTOR_TYPE_STORAGE_BUFFER};
  vk::ComputePipeline a(ctx, "scale_buffer", b, 8, {std::bit_cast<uint32_t>(1.25f)});
  const size_t programs = ctx.programCount();
  vk::ComputePipeline same(ctx, "scale_buffer", b, 8, {std::bit_cast<uint32_t>(1.25f)});
  EXPECT_EQ(ctx.programCount(), programs);
  EXPECT_EQ(same.handle(), a.handle());
  EXPECT_EQ(same.createMs(), 0.0);
  vk::ComputePipeline other(ctx, "scale_buffer", b, 8, {std::bit_cast<uint32_t>(-2.0f)});
  EXPECT_EQ(ctx.programCount(), programs + 1);
  EXPECT_NE(other.handle(), a.handle());
  const uint32_t n = 256;
  std::vector<float> host(n, 1.0f);
  vk::Buffer x(ctx, n * sizeof(float)), y(ctx, n * sizeof(float));
  vk::upload(ctx, x, host.data(), n * sizeof(float));
  vk::upload(ctx, y, host.data(), n * sizeof(float));
  VkDescriptorSet sx = same.makeSet({&x}), sy = other.makeSet({&y});
  struct { uint32_t count; float factor; } push{n, 2.0f};
  ctx.submit([&](vk::Sequence& cmd) {
    same.dispatch(cmd, sx, &push, vk::groupsFor(n, 64));
    other.dispatch(cmd, sy, &push, vk::groupsFor(n, 64));
    vk::computeBarrier(cmd);
  });
  std::vector<float> ox(n), oy(n);
  vk::download(ctx, x, ox.data(), n * sizeof(float));
  vk::download(ctx, y, oy.data(), n * sizeof(float));
  for (uint32_t i = 0; i < n; ++i) {
    ASSERT_EQ(ox[i], 2.0f + 1.25f) << i;
    ASSERT_EQ(oy[i], 2.0f - 2.0f) << i;
  }
  test::expectNoValidationErrors();
}

TEST(VkEngine, HostVisibleBuffersAreMapped) {
  vk::Context& ctx = test::gpu();
  vk::Buffer up(ctx, 64, vk::MemoryUse::Upload);
  vk::Buffer down(ctx, 64, vk::MemoryUse::Readback);
  ASSERT_NE(up.mapped(), nullptr);
  ASSERT_NE(down.mapped(), nullptr);
  auto v = up.view<uint32_t>();
  for (size_t i = 0; i < v.size(); ++i) v[i] = uint32_t(i * 7);
  ctx.submit([&](vk::Sequence& cmd) { vk::recordCopy(cmd, up, down, 64); vk::transferBarrier(cmd); });
  auto w = down.view<uint32_t>();
  for (size_t i = 0; i < w.size(); ++i) EXPECT_EQ(w[i], i * 7);
  test::expectNoValidationErrors();
}

TEST(VkEngine, DeviceFilterThatMatchesNothingIsAClearError) {
  vk::ContextOptions o;
  o.device = "no-such-device-xyz";
  o.pipelineCacheDir = "none";
  try {
    vk::Context c(o);
    FAIL() << "expected an error";
  } catch (const std::exception& e) {
    EXPECT_NE(std::string(e.what()).find("no-such-device-xyz"), std::string::npos) << e.what();
  }
}

TEST(VkEngine, PipelineCacheIsWrittenAndReloaded) {
  namespace fs = std::filesystem;
  const fs::path dir = fs::temp_directory_path() / ("spt-cache-test-" + std::to_string(::getpid()));
  fs::remove_all(dir);
  {
    vk::ContextOptions o;
    o.pipelineCacheDir = dir.string();
    vk::Context c(o);
    vk::ComputePipeline p(c, "scale_buffer", {VK_DESCRIPTOR_TYPE_STORAGE_BUFFER}, 8);
  }
  ASSERT_TRUE(fs::exists(dir));
  size_t files = 0;
  for (auto& e : fs::directory_iterator(dir)) {
    if (e.is_directory()) {
      EXPECT_EQ(e.path().filename(), "spirv");  // the specialized modules (spirv_specialize.h)
      continue;
    }
    ++files;
    EXPECT_EQ(e.path().extension(), ".bin");  // nothing was dispatched: no warm list, no lock
  }
  EXPECT_EQ(files, 1u);
  {
    vk::ContextOptions o;
    o.pipelineCacheDir = dir.string();
    vk::Context c(o);  // loads the file; a bad blob would throw here
    vk::ComputePipeline p(c, "scale_buffer", {VK_DESCRIPTOR_TYPE_STORAGE_BUFFER}, 8);
  }
  fs::remove_all(dir);
}

// Contexts that end together (spt presets warm runs one per core) all keep their programs in
// the warm list: its read-merge-replace is under a file lock (it once lost the others' keys).
TEST(VkEngine, WarmListKeepsTheProgramsOfContextsEndingTogether) {
  namespace fs = std::filesystem;
  const fs::path dir = fs::temp_directory_path() / ("spt-warm-test-" + std::to_string(::getpid()));
  fs::remove_all(dir);
  const int n = 6;
  const std::vector<VkDescriptorType> b{VK_DESCRIPTOR_TYPE_STORAGE_BUFFER};
  std::vector<std::string> keys(n);
  std::latch compiled(n);
  std::vector<std::thread> threads;
  for (int i = 0; i < n; ++i)
    threads.emplace_back([&, i] {
      vk::ContextOptions o;
      o.pipelineCacheDir = dir.string();
      vk::Context c(o);
      vk::ComputePipeline p(c, "scale_buffer", b, 8, {std::bit_cast<uint32_t>(float(i) + 0.5f)});
      keys[size_t(i)] = p.programKey();
      vk::Buffer data(c, 64 * sizeof(float));
      VkDescriptorSet set = p.makeSet({&data});
      struct { uint32_t count; float factor; } push{0, 1.0f};
      c.submit([&](vk::Sequence& cmd) { p.dispatch(cmd, set, &push, 1); });
      compiled.arrive_and_wait();  // every Context saves its list at once, in its destructor
    });
  for (auto& t : threads) t.join();
  vk::ContextOptions o;
  o.pipelineCacheDir = dir.string();
  vk::Context later(o);
  for (const std::string& k : keys) EXPECT_TRUE(later.programIsWarm(k)) << k;
  for (auto& e : fs::directory_iterator(dir))
    EXPECT_EQ(e.path().string().find(".tmp."), std::string::npos) << e.path();
  fs::remove_all(dir);
}

namespace {
// Whether a module still has a specialization constant (an OpDecorate … SpecId).
bool hasSpecId(std::span<const uint32_t> words) {
  for (size_t i = 5; i < words.size();) {
    const uint32_t count = words[i] >> 16, opcode = words[i] & 0xFFFF;
    if (count == 0) return false;
    if (opcode == 71 /* OpDecorate */ && count >= 3 && words[i + 2] == 1 /* SpecId */) return true;
    i += count;
  }
  return false;
}
}  // namespace

// The specialized module has its constants frozen (no SpecId left) and the values folded in;
// the pptbf shader of a file's variant shrinks; results are kept on disk and read back, a
// corrupt file is made again. (That pipelines made from it compute the same as before: every
// GPU test runs on specialized modules against the C++ reference, and cli_test compares spt
// render's files with SPT_SPIRV_OPT=0's byte for byte.)
TEST(VkEngine, SpecializedSpirvIsFrozenSmallerAndCached) {
  namespace fs = std::filesystem;
  const auto scale = shaders::spirv("scale_buffer");
  ASSERT_TRUE(hasSpecId(scale));
  const std::vector<uint32_t> offset{std::bit_cast<uint32_t>(0.75f)};
  const std::vector<uint32_t> s = vk::specializeSpirv(scale, offset);
  EXPECT_EQ(s[0], 0x07230203u);
  EXPECT_FALSE(hasSpecId(s));
  bool found = false;  // the frozen value is an OpConstant float 0.75
  for (size_t i = 5; i < s.size();) {
    const uint32_t count = s[i] >> 16, opcode = s[i] & 0xFFFF;
    if (opcode == 43 /* OpConstant */ && count == 4 && s[i + 3] == offset[0]) found = true;
    i += count ? count : 1;
  }
  EXPECT_TRUE(found);
  EXPECT_NE(vk::specializeSpirv(scale, {std::bit_cast<uint32_t>(-1.0f)}), s);

  // A cache-only pptbf variant with the file's switches folded in (cells/stones_seg_scrop's).
  const auto pptbf = shaders::spirv("pptbf");
  const std::vector<uint32_t> variant{1, 1, 1, 1, 1, 0, 1, 0};
  const std::vector<uint32_t> p = vk::specializeSpirv(pptbf, variant);
  EXPECT_FALSE(hasSpecId(p));
  EXPECT_LT(p.size(), pptbf.size() * 3 / 4) << p.size() << " words of " << pptbf.size();

  const fs::path dir = fs::temp_directory_path() / ("spt-spirv-test-" + std::to_string(::getpid()));
  fs::remove_all(dir);
  const std::string path = vk::specializedSpirvPath(dir.string(), "scale_buffer", scale, offset);
  auto first = vk::specializedSpirv(dir.string(), "scale_buffer", scale, offset);
  EXPECT_FALSE(first.fromDisk);
  EXPECT_EQ(first.words, s);
  ASSERT_TRUE(fs::exists(path));
  EXPECT_EQ(fs::file_size(path), s.size() * 4);
  auto second = vk::specializedSpirv(dir.string(), "scale_buffer", scale, offset);
  EXPECT_TRUE(second.fromDisk);
  EXPECT_EQ(second.words, s);
  fs::resize_file(path, 7);  // half-written by a crashed process, say
  auto third = vk::specializedSpirv(dir.string(), "scale_buffer", scale, offset);
  EXPECT_FALSE(third.fromDisk);
  EXPECT_EQ(third.words, s);
  EXPECT_EQ(fs::file_size(path), s.size() * 4);
  EXPECT_NE(vk::specializedSpirvPath(dir.string(), "scale_buffer", scale, {0}), path);
  size_t files = 0;
  for (auto& e : fs::directory_iterator(dir / "spirv")) files += e.path().extension() == ".spv";
  EXPECT_EQ(files, 1u);  // no temp file left behind
  auto none = vk::specializedSpirv("", "scale_buffer", scale, offset);
  EXPECT_FALSE(none.fromDisk);
  EXPECT_EQ(none.words, s);
  fs::remove_all(dir);
}

TEST(VkEngine, ValidationLayerReportsMisuse) {
  // Its own context, so the deliberate error does not count against the shared one.
  vk::ContextOptions o;
  o.validation = true;
  o.pipelineCacheDir = "none";
  vk::Context c(o);
  VkBufferCreateInfo ci{VK_STRUCTURE_TYPE_BUFFER_CREATE_INFO};
  ci.size = 0;  // invalid: VUID-VkBufferCreateInfo-size-00912
  ci.usage = VK_BUFFER_USAGE_STORAGE_BUFFER_BIT;
  VkBuffer b = VK_NULL_HANDLE;
  VkResult r = vkCreateBuffer(c.device(), &ci, nullptr, &b);
  if (r == VK_SUCCESS && b) vkDestroyBuffer(c.device(), b, nullptr);
  EXPECT_GE(c.validationErrorCount(), 1u) << "the validation layer did not report a zero-sized buffer";
}
