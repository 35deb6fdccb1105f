// The synthesis session in the engine (engine/synthesis/session.h) and its recipe
// (engine/synthesis/recipe.h): tiles in flight give the window computed at once; every
// synthesis parameter survives the recipe's round trip; a recipe without the fields added later
// reads the values runs had before; bad recipe values are one line naming the field and range.
#include <gtest/gtest.h>

#include <nlohmann/json.hpp>

#include <cstring>
#include <memory>
#include <vector>

#include "engine/synthesis/recipe.h"
#include "engine/synthesis/session.h"
#include "support/gpu_env.h"

using namespace spt;
using namespace spt::synthesis;

namespace {
const std::string kData = std::string(SPT_TEST_DATA_DIR) + "/exemplars/";

Session::Builder cellsBuilder() {
  Session::Builder b;
  b.exemplar(kData + "cells/exemplar.png").structure(kData + "cells/structure.png").params(kData + "cells/pptbf_params.txt");
  b.size(150, 110).origin(-333, 71).seed(7);
  return b;
}
}  // namespace

TEST(SynthesisSession, TilesInFlightEqualTheWindowAtOnce) {
  vk::Context& ctx = test::gpu();
  auto session = cellsBuilder().build(ctx);
  const Rect w = session->window();
  const SessionTile whole = session->run(w);
  ASSERT_EQ(whole.result.coords.size(), size_t(w.area()));
  std::vector<glm::ivec2> tiled(size_t(w.area()));
  std::vector<glm::vec4> guidance(size_t(w.area()));
  int tiles = 0, lastTop = INT32_MAX;
  session->runTiled(w, 64, [&](const SessionTile& t) {
    ++tiles;
    EXPECT_LE(t.rect.y0, lastTop);  // rows of tiles from the top
    lastTop = t.rect.y0;
    for (int y = 0; y < t.rect.h; ++y)
      for (int x = 0; x < t.rect.w; ++x) {
        const size_t dst = size_t(t.rect.y0 - w.y0 + y) * w.w + (t.rect.x0 - w.x0 + x);
        tiled[dst] = t.result.coords[size_t(y) * t.rect.w + x];
        guidance[dst] = t.guidance[size_t(y) * t.rect.w + x];
      }
  });
  EXPECT_EQ(tiles, 3 * 2);
  EXPECT_EQ(tiled, whole.result.coords);
  EXPECT_EQ(0, std::memcmp(guidance.data(), whole.guidance.data(), guidance.size() * sizeof(glm::vec4)));
  test::expectNoValidationErrors();
}

// The viewer's texture jobs: a window recorded in many short parts (Synthesizer::record's split
// with partPixels: the guidance's PPTBF in bands of rows, its structure passes apart, cuts between
// correction sub-passes), submitted in order, gives the window of one submission bit for bit.
TEST(SynthesisSession, AWindowInManyPartsEqualsItInOne) {
  vk::Context& ctx = test::gpu();
  auto reference = cellsBuilder().build(ctx);
  const Rect w = reference->window();
  const SessionTile whole = reference->run(w);
  auto session = cellsBuilder().build(ctx);  // its own guidance cache: every level's PPTBF is rendered in bands
  Synthesizer::Workspace ws(session->synthesizer());
  std::vector<std::unique_ptr<vk::Sequence>> parts;
  parts.push_back(std::make_unique<vk::Sequence>(ctx));
  session->synthesizer().record(
      *parts.back(), w, session->guidance(), ws, true, true,
      [&](vk::Sequence&) -> vk::Sequence& {
        parts.push_back(std::make_unique<vk::Sequence>(ctx));
        return *parts.back();
      },
      2048);
  const int levels = int(session->synthesizer().exemplar().levels);
  EXPECT_GT(int(parts.size()), 4 * levels) << "cuts inside the levels, not only between them";
  for (auto& p : parts) p->submit();
  parts.back()->wait();
  const SynthesisResult r = ws.result();
  EXPECT_EQ(r.coords, whole.result.coords);
  ASSERT_EQ(r.maps.size(), whole.result.maps.size());
  for (size_t m = 0; m < r.maps.size(); ++m)
    EXPECT_EQ(0, std::memcmp(r.maps[m].data(), whole.result.maps[m].data(), r.maps[m].size() * sizeof(glm::vec4)));
  test::expectNoValidationErrors();
}

TEST(SynthesisRecipe, EverySynthesisParameterRoundTrips) {
  Recipe r = cellsBuilder().recipe();
  Params& p = r.synth;
  // Every field away from its default (each read back must match).
  p.seed = 123456789u;
  p.levels = 4;
  p.initBlock = 8;
  p.initCandidates = 33;
  p.passSchedule = {2, 3, 5};
  p.jitter = 0.3f;
  p.jitterFinest = 0.05f;
  p.randomSamples = 3;
  p.randomRadius = 9;
  p.randomPenalty = 1.5f;
  p.guidanceWeight = 2.5f;
  p.labelWeight = 0.7f;
  p.kCoherence = 4;
  p.kCoherencePenalty = 0.25f;
  p.coherencePenalty = 3.0f;
  p.signWeight = 9.0f;
  p.guidanceWeightFinest = 1.25f;
  p.signWeightFinest = 5.0f;
  p.validRegion = false;
  r.distanceWeight = 0.75f;
  r.analysisKCoherence = 3;
  r.analysisKChecks = 50;
  const nlohmann::json j = r.toJson();
  const Recipe back = Recipe::fromJson(j, "recipe.json");
  EXPECT_EQ(back.toJson(), j);
  const Params& q = back.synth;
  EXPECT_EQ(q.seed, p.seed);
  EXPECT_EQ(q.levels, p.levels);
  EXPECT_EQ(q.initBlock, p.initBlock);
  EXPECT_EQ(q.initCandidates, p.initCandidates);
  EXPECT_EQ(q.passSchedule, p.passSchedule);
  EXPECT_EQ(q.jitter, p.jitter);
  EXPECT_EQ(q.jitterFinest, p.jitterFinest);
  EXPECT_EQ(q.randomSamples, p.randomSamples);
  EXPECT_EQ(q.randomRadius, p.randomRadius);
  EXPECT_EQ(q.randomPenalty, p.randomPenalty);
  EXPECT_EQ(q.guidanceWeight, p.guidanceWeight);
  EXPECT_EQ(q.labelWeight, p.labelWeight);
  EXPECT_EQ(q.kCoherence, p.kCoherence);
  EXPECT_EQ(q.kCoherencePenalty, p.kCoherencePenalty);
  EXPECT_EQ(q.coherencePenalty, p.coherencePenalty);
  EXPECT_EQ(q.signWeight, p.signWeight);
  EXPECT_EQ(q.guidanceWeightFinest, p.guidanceWeightFinest);
  EXPECT_EQ(q.signWeightFinest, p.signWeightFinest);
  EXPECT_EQ(q.validRegion, p.validRegion);
  EXPECT_EQ(back.distanceWeight, r.distanceWeight);
  EXPECT_EQ(back.analysisKCoherence, r.analysisKCoherence);
  EXPECT_EQ(back.analysisKChecks, r.analysisKChecks);
  // The synthesis object holds exactly these fields: a new member must join the recipe table
  // (and this test), or the size changes.
  static_assert(sizeof(Params) == 18 * 4 + sizeof(std::vector<int>),
                "a new synthesis parameter: add it to recipe.cpp's table and here");
}

TEST(SynthesisRecipe, FieldsAddedLaterReadAsOlderRunsHadThem) {
  nlohmann::json j = cellsBuilder().recipe().toJson();
  for (const char* k : {"coherence_penalty", "sign_weight", "k_coherence", "k_coherence_penalty", "guidance_weight_finest",
                        "sign_weight_finest", "valid_region"})
    j["synthesis"].erase(k);
  j.erase("analysis");
  // Before the per-level schedule: one count for the finest level and one for every coarser one.
  j["synthesis"].erase("passes");
  j["synthesis"]["passes_finest"] = 1;
  j["synthesis"]["passes_coarse"] = 3;
  const Recipe r = Recipe::fromJson(j, "old.json");
  EXPECT_EQ(r.synth.passSchedule, (std::vector<int>{1, 3}));
  EXPECT_EQ(r.synth.passes(0), 1);
  EXPECT_EQ(r.synth.passes(5), 3);
  EXPECT_EQ(r.synth.coherencePenalty, 0.0f);
  EXPECT_EQ(r.synth.signWeight, 0.0f);
  EXPECT_EQ(r.synth.kCoherence, 0);
  EXPECT_EQ(r.synth.kCoherencePenalty, 0.5f);
  EXPECT_EQ(r.synth.guidanceWeightFinest, -1.0f);
  EXPECT_EQ(r.synth.signWeightFinest, -1.0f);
  EXPECT_FALSE(r.synth.validRegion);
  EXPECT_EQ(r.distanceWeight, 0.5f);
  EXPECT_EQ(r.analysisKCoherence, 0);
  // A value out of range names the file, the field and the range.
  for (const auto& [passes, message] : std::vector<std::pair<nlohmann::json, std::string>>{
           {nlohmann::json::array({1, 17}), "old.json: synthesis.passes[1] = 17 is outside [0.0, 16.0] or not an integer"},
           {nlohmann::json::array(), "old.json: synthesis.passes = [] is not a list of 1 to 16 pass counts"},
           {2, "old.json: synthesis.passes = 2 is not a list of 1 to 16 pass counts"}}) {
    nlohmann::json bad = j;
    bad["synthesis"]["passes"] = passes;
    try {
      (void)Recipe::fromJson(bad, "old.json");
      ADD_FAILURE() << "accepted passes " << passes.dump();
    } catch (const RecipeError& e) {
      EXPECT_NE(std::string(e.what()).find(message), std::string::npos) << e.what();
    }
  }
  j["synthesis"]["jitter"] = 1.5;
  try {
    (void)Recipe::fromJson(j, "old.json");
    FAIL() << "accepted jitter 1.5";
  } catch (const RecipeError& e) {
    EXPECT_NE(std::string(e.what()).find("old.json: synthesis.jitter = 1.5 is outside [0.0, 1.0]"), std::string::npos)
        << e.what();
  }
}
