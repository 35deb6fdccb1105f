#include "app/viewer/texture_tiles.h"

#include <algorithm>
#include <cstdio>
#include <cstdlib>

#include "engine/io/image_io.h"
#include "engine/vk/barriers.h"
#include "engine/vk/context.h"

namespace spt::viewer {

TextureTiles::TextureTiles(vk::Context& ctx, TileCache& cache) : ctx_(ctx), cache_(cache) {}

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
    if (f.timestamps) {
      jobDeviceMs_ += f.timestamps->elapsedMs(0, 1);
      freeTimestamps_.push_back(std::move(f.timestamps));
    }
    if (f.done) f.done();
  }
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

TextureTiles::Part& TextureTiles::newPart() {
  Part p{std::make_unique<vk::Sequence>(ctx_), nullptr};
  if (ctx_.hasTimestamps()) {
    if (freeTimestamps_.empty()) freeTimestamps_.push_back(std::make_unique<vk::Timestamps>(ctx_, 2));
    p.timestamps = std::move(freeTimestamps_.back());
    freeTimestamps_.pop_back();
    p.timestamps->reset(*p.seq);
    p.timestamps->write(*p.seq, 0);
  }
  parts_.push_back(std::move(p));
  return parts_.back();
}

void TextureTiles::endPart(Part& p) {
  if (p.timestamps) p.timestamps->write(*p.seq, 1);
}

bool TextureTiles::startTile(Tile& tile, uint64_t frame) {
  if (busy() || !needsWork(tile)) return false;
  if (!tile.slot && !cache_.assignSlot(tile, frame)) return false;
  const int t = tileSize(TileKind::Texture);
  const synthesis::Rect rect{int(tile.key.tx) * t, int(tile.key.ty) * t, t, t};
  session_->synthesizer().record(*newPart().seq, rect, session_->guidance(), *workspace_, false, true,
                                 [this](vk::Sequence&) -> vk::Sequence& {
                                   endPart(parts_.back());
                                   return *newPart().seq;
                                 });
  // The first map (the exemplar's colour) of the window into the slot.
  vk::Sequence& last = *parts_.back().seq;
  vk::beforeTransferWrite(last);
  vk::recordCopy(last, workspace_->maps(), tile.slot->colour, size_t(t) * t * 16);
  vk::transferBarrier(last);
  endPart(parts_.back());
  jobKey_ = tile.key;
  jobSerial_ = tile.serial;
  jobParts_ = int(parts_.size());
  tile.textureSubmitted = true;
  ++tile.pendingSequences;
  tile.lastUsedFrame = std::max(tile.lastUsedFrame, frame);
  return true;
}

double TextureTiles::continueJob(double budgetMs) {
  const double perPart = tileMs_ / std::max(jobParts_, 1);
  double used = 0;
  while (!parts_.empty() && (used == 0 || used + perPart <= budgetMs)) {
    InFlight f{std::move(*parts_.front().seq), std::move(parts_.front().timestamps), {}};
    parts_.pop_front();
    const bool last = parts_.empty();
    const TileKey key = jobKey_;
    const uint64_t serial = jobSerial_;
    f.done = [this, key, serial, last] {
      if (!last) return;
      tileMs_ = 0.6 * tileMs_ + 0.4 * jobDeviceMs_;
      jobDeviceMs_ = 0;
      Tile* tl = cache_.find(key);
      if (!tl || tl->serial != serial) return;
      --tl->pendingSequences;
      tl->textureDone = true;
      ++tl->contentVersion;
    };
    f.seq.submit();
    inFlight_.push_back(std::move(f));
    used += perPart;
  }
  return used;
}

void TextureTiles::dropJob() {
  if (parts_.empty()) return;
  for (Part& p : parts_)
    if (p.timestamps) freeTimestamps_.push_back(std::move(p.timestamps));
  parts_.clear();  // unsubmitted: discarded (the engine's tracked state ignores them)
  jobDeviceMs_ = 0;
  if (Tile* tl = cache_.find(jobKey_); tl && tl->serial == jobSerial_) {
    --tl->pendingSequences;
    tl->textureSubmitted = false;
  }
}

}  // namespace spt::viewer
