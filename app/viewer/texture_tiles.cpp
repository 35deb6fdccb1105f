#include "app/viewer/texture_tiles.h"

#include <algorithm>
#include <cstdio>
#include <cstdlib>
#include <stdexcept>

#include "engine/io/image_io.h"
#include "engine/vk/barriers.h"
#include "engine/vk/context.h"

namespace spt::viewer {
namespace {
// A job's parts hold at most about this many PPTBF pixels of work: a frame submits at least one
// part, so the largest part bounds a frame while the user drags (uncut, a tile's finest guidance
// was one part of ≈ 50 ms on lavapipe, 2 cores; a 2×2 job's ≈ 180 ms). While the user drags or
// zooms: ≈ 8 ms parts; otherwise ≈ 40 ms (fewer submissions; the frame budget is 100 ms).
constexpr long long kInteractivePartPixels = 16 * 1024, kPartPixels = 96 * 1024;
}  // namespace

TextureTiles::TextureTiles(vk::Context& ctx, TileCache& cache) : ctx_(ctx), cache_(cache), timestamps_(ctx, 2) {}

TextureTiles::~TextureTiles() {
  dropJob();
  drain();
  if (build_.valid()) build_.wait();
  workspace_.reset();
  session_.reset();
}

void TextureTiles::drain() {
  while (!inFlight_.empty()) {
    inFlight_.front().seq.wait();
    poll();
  }
}

void TextureTiles::setInputs(const TextureInputs& in) {
  if (in == inputs_) return;
  const bool rebuild = in.exemplar != inputs_.exemplar || in.structure != inputs_.structure ||
                       in.paramsSource != inputs_.paramsSource || in.paramsName != inputs_.paramsName ||
                       in.scale != inputs_.scale || !session_;
  inputs_ = in;
  ++generation_;
  if (!configured()) return;
  if (!rebuild) {
    applySettings();
    return;
  }
  if (in.scale) scale_ = *in.scale;
  else if (in.exemplarWidth > 0) scale_ = synthesis::defaultScale(in.exemplarWidth);
  buildGeneration_ = generation_;
  // Started by the next poll (after a frame is shown); one build at a time: a newer request waits
  // for the running one, whose result is then dropped.
  rebuildPending_ = true;
}

void TextureTiles::startBuild() {
  rebuildPending_ = false;
  const TextureInputs in = inputs_;
  const uint64_t gen = buildGeneration_;
  build_ = std::async(std::launch::async, [this, in, gen] {
    Built b;
    b.generation = gen;
    synthesis::Session::Builder builder;
    builder.exemplar(in.exemplar).structure(in.structure).size(tileSize(TileKind::Texture), tileSize(TileKind::Texture));
    if (in.paramsSource == "preset") builder.preset(in.paramsName);
    else builder.params(in.paramsName);
    if (in.threshold) builder.threshold(*in.threshold);
    if (in.scale) builder.scale(*in.scale);
    builder.chi(in.chi).epsilon(in.epsilon).seed(in.seed);
    b.session = builder.build(ctx_);
    // The preview's colours: the exemplar's mean over its foreground and its background.
    const auto& inputs = b.session->inputs();
    const io::Image& ex = inputs.exemplar;
    glm::dvec4 sum[2]{glm::dvec4(0), glm::dvec4(0)};
    double n[2] = {0, 0};
    for (int y = 0; y < ex.height; ++y)
      for (int x = 0; x < ex.width; ++x) {
        const int fgPixel = inputs.structure(x, ex.height - 1 - y) ? 1 : 0;  // structure is bottom-up
        glm::dvec4 c(0);
        for (int ch = 0; ch < std::min(ex.channels, 3); ++ch) c[ch] = ex.at(x, y, ch);
        if (ex.channels < 3) c = glm::dvec4(c.r, c.r, c.r, 1);
        sum[fgPixel] += c;
        n[fgPixel] += 1;
      }
    b.fg = glm::vec4(n[1] > 0 ? sum[1] / n[1] : glm::dvec4(0.5));
    b.bg = glm::vec4(n[0] > 0 ? sum[0] / n[0] : glm::dvec4(0.5));
    b.channels = ex.channels;
    return b;
  });
}

void TextureTiles::applySettings() {
  if (!session_) return;
  synthesis::Session& s = *session_;
  s.guidance().setChi(float(inputs_.chi));
  s.guidance().setEpsilon(inputs_.epsilon);
  s.guidance().setForegroundFraction(inputs_.threshold ? *inputs_.threshold : s.recipe().params.threshold);
  synthesis::Params p = s.synthesizer().params();
  p.seed = inputs_.seed;
  s.synthesizer().setParams(p);
  sessionGeneration_ = buildGeneration_;
}

std::optional<std::string> TextureTiles::poll() {
  while (!inFlight_.empty() && inFlight_.front().seq.poll()) {
    InFlight f = std::move(inFlight_.front());
    inFlight_.pop_front();
    timestamps_.add(std::move(f.timestamps), Measured{f.shape, f.index, f.tiles, f.last});
    if (f.done) f.done();
  }
  timestamps_.drain([this](const vk::Timestamps& ts, const Measured& m) { learn(ts, m); });
  if (!build_.valid() && rebuildPending_) startBuild();
  if (!build_.valid() || build_.wait_for(std::chrono::seconds(0)) != std::future_status::ready) return std::nullopt;
  try {
    Built b = build_.get();
    if (rebuildPending_) startBuild();
    if (b.generation != buildGeneration_) return std::nullopt;  // superseded
    dropJob();
    drain();
    workspace_.reset();
    session_ = std::move(b.session);
    workspace_ = std::make_unique<synthesis::Synthesizer::Workspace>(session_->synthesizer());
    scale_ = session_->recipe().scale;
    fg_ = b.fg;
    bg_ = b.bg;
    channels_ = b.channels;
    applySettings();
    return std::nullopt;
  } catch (const std::exception& e) {
    if (rebuildPending_) startBuild();
    return std::string(e.what());
  }
}

void TextureTiles::learn(const vk::Timestamps& ts, const Measured& m) {
  const double ms = ts.elapsedMs(0, 1);
  std::vector<double>& parts = partMs_[m.shape];
  if (parts.size() <= size_t(m.index)) parts.resize(size_t(m.index) + 1, -1.0);
  double& est = parts[size_t(m.index)];
  est = est < 0 ? ms : 0.6 * est + 0.4 * ms;
  if (m.index == 0) jobDeviceMs_ = 0, jobPartsRead_ = 0;
  jobDeviceMs_ += ms;
  ++jobPartsRead_;
  if (m.last && jobPartsRead_ == m.index + 1) {
    auto [it, fresh] = jobMs_.try_emplace(m.tiles, jobDeviceMs_);
    if (!fresh) it->second = 0.6 * it->second + 0.4 * jobDeviceMs_;
  }
}

TextureTiles::Part& TextureTiles::newPart() {
  Part p{std::make_unique<vk::Sequence>(ctx_), timestamps_.take()};
  if (p.timestamps) {
    p.timestamps->reset(*p.seq);
    p.timestamps->write(*p.seq, 0);
  }
  parts_.push_back(std::move(p));
  return parts_.back();
}

void TextureTiles::endPart(Part& p) {
  if (p.timestamps) p.timestamps->write(*p.seq, 1);
}

double TextureTiles::partEstimate(int index) const {
  if (auto it = partMs_.find(jobShape_); it != partMs_.end()) {
    const std::vector<double>& parts = it->second;
    if (size_t(index) < parts.size() && parts[size_t(index)] >= 0) return parts[size_t(index)];
    // A part of a known shape not timed yet: the costliest one timed so far. The job's average
    // (below) had let the first drag into unseen plane submit 4 parts of 5–11 ms a frame on a
    // 5 ms guess: 10 frames of 45–106 ms before every part of the shape had been timed once.
    double most = -1;
    for (double ms : parts) most = std::max(most, ms);
    if (most > 0) return most;
  }
  return jobMs(int(jobKeys_.size())) / std::max(jobParts_, 1);
}

double TextureTiles::jobMs(int tiles) const {
  if (auto it = jobMs_.find(tiles); it != jobMs_.end()) return it->second;
  // Per tile, the costliest of the jobs timed (a small job pays more margin per tile).
  double perTile = -1;
  for (const auto& [n, ms] : jobMs_) perTile = std::max(perTile, ms / n);
  return perTile > 0 ? perTile * tiles : 150.0 * tiles;
}

bool TextureTiles::startJob(const std::vector<Tile*>& tiles, uint64_t frame, bool interactive) {
  if (busy() || tiles.empty()) return false;
  for (Tile* tl : tiles)
    if (!needsWork(*tl)) return false;
  int64_t tx0 = tiles[0]->key.tx, tx1 = tx0, ty0 = tiles[0]->key.ty, ty1 = ty0;
  for (Tile* tl : tiles) {
    tx0 = std::min(tx0, tl->key.tx), tx1 = std::max(tx1, tl->key.tx);
    ty0 = std::min(ty0, tl->key.ty), ty1 = std::max(ty1, tl->key.ty);
  }
  if (size_t((tx1 - tx0 + 1) * (ty1 - ty0 + 1)) != tiles.size())
    throw std::logic_error("texture tiles: a job's tiles must fill a rectangle");
  for (Tile* tl : tiles)
    if (!tl->slot && !cache_.assignSlot(*tl, frame)) return false;
  const int t = tileSize(TileKind::Texture);
  const synthesis::Rect rect{int(tx0) * t, int(ty0) * t, int(tx1 - tx0 + 1) * t, int(ty1 - ty0 + 1) * t};
  session_->synthesizer().record(*newPart().seq, rect, session_->guidance(), *workspace_, false, true,
                                 [this](vk::Sequence&) -> vk::Sequence& {
                                   endPart(parts_.back());
                                   return *newPart().seq;
                                 },
                                 interactive ? kInteractivePartPixels : kPartPixels);
  // The first map (the exemplar's colour) of each tile's part of the window into its slot: the
  // window's maps are rows of rect.w vec4, bottom-up like the tiles'.
  vk::Sequence& last = *parts_.back().seq;
  vk::beforeTransferWrite(last);
  jobKeys_.clear();
  jobSerials_.clear();
  for (Tile* tl : tiles) {
    const size_t row = size_t(t) * 16;
    if (tiles.size() == 1) {
      vk::recordCopy(last, workspace_->maps(), tl->slot->colour, row * t);
    } else {
      copyRegions_.clear();
      const size_t x = size_t(tl->key.tx - tx0) * t, y = size_t(tl->key.ty - ty0) * t;
      for (int r = 0; r < t; ++r)
        copyRegions_.push_back({((y + r) * size_t(rect.w) + x) * 16, size_t(r) * row, row});
      vk::recordCopyRegions(last, workspace_->maps(), tl->slot->colour, copyRegions_);
    }
    jobKeys_.push_back(tl->key);
    jobSerials_.push_back(tl->serial);
    tl->textureSubmitted = true;
    ++tl->pendingSequences;
    tl->lastUsedFrame = std::max(tl->lastUsedFrame, frame);
  }
  vk::transferBarrier(last);
  endPart(parts_.back());
  jobParts_ = int(parts_.size());
  jobShape_ = 2 * int(tiles.size()) + (interactive ? 1 : 0);
  jobPartsSubmitted_ = 0;
  return true;
}

double TextureTiles::continueJob(double budgetMs) {
  const int n = int(jobKeys_.size());
  double used = 0;
  while (!parts_.empty()) {
    const double est = partEstimate(jobPartsSubmitted_);
    if (used > 0 && used + est > budgetMs) break;
    InFlight f{std::move(*parts_.front().seq), std::move(parts_.front().timestamps), {}, jobShape_, jobPartsSubmitted_++, n};
    parts_.pop_front();
    const bool last = parts_.empty();
    f.last = last;
    f.done = [this, keys = jobKeys_, serials = jobSerials_, last] {
      if (!last) return;
      for (size_t i = 0; i < keys.size(); ++i) {
        Tile* tl = cache_.find(keys[i]);
        if (!tl || tl->serial != serials[i]) continue;
        --tl->pendingSequences;
        tl->textureDone = true;
        ++tl->contentVersion;
      }
    };
    f.seq.submit();
    inFlight_.push_back(std::move(f));
    used += est;
  }
  return used;
}

void TextureTiles::dropJob() {
  if (parts_.empty()) return;
  for (Part& p : parts_) timestamps_.giveBack(std::move(p.timestamps));
  parts_.clear();  // unsubmitted: discarded (the engine's tracked state ignores them)
  for (size_t i = 0; i < jobKeys_.size(); ++i)
    if (Tile* tl = cache_.find(jobKeys_[i]); tl && tl->serial == jobSerials_[i]) {
      --tl->pendingSequences;
      tl->textureSubmitted = false;
    }
  jobKeys_.clear();
  jobSerials_.clear();
}

}  // namespace spt::viewer
