#include "engine/synthesis/session.h"

#include <chrono>
#include <cmath>
#include <cstdio>
#include <deque>
#include <future>
#include <regex>
#include <set>

#include "engine/io/atomic_file.h"
#include "engine/io/presets.h"
#include "engine/io/staged_dir.h"
#include "engine/structure/exemplar_analysis.h"
#include "engine/vk/sequence.h"

namespace spt::synthesis {
namespace fs = std::filesystem;

namespace {

double nowSeconds() {
  using namespace std::chrono;
  return duration<double>(steady_clock::now().time_since_epoch()).count();
}

using io::absolutePath;

const std::set<std::string> kReservedNames{"albedo", "coords", "structure", "band", "recipe"};

}  // namespace

// ---- inputs ----

SessionInputs loadInputs(const Recipe& r, bool verifyHashes) {
  SessionInputs in;
  auto checkHash = [&](const fs::path& p, const std::string& want) {
    const std::string h = fileHash(p);
    if (verifyHashes && h != want)
      throw RecipeError(p.string() + ": changed since the recipe was written (content hash " + h + ", recipe " + want + ")");
    return h;
  };
  in.exemplarHash = checkHash(r.exemplar, r.exemplarHash);
  in.exemplar = io::readImage(r.exemplar, size_t(structure::kMaxPixels));
  if (in.exemplar.channels > 4) throw RecipeError(r.exemplar.string() + ": more than 4 channels");
  if (std::min(in.exemplar.width, in.exemplar.height) < 8)
    throw RecipeError(r.exemplar.string() + ": " + std::to_string(in.exemplar.width) + "x" +
                      std::to_string(in.exemplar.height) +
                      " is smaller than the 5x5 synthesis neighbourhood needs (at least 8x8)");
  for (const auto& m : r.maps) {
    in.mapHashes.push_back(checkHash(m.path, m.hash));
    io::Image im = io::readImage(m.path, size_t(structure::kMaxPixels));
    if (im.width != in.exemplar.width || im.height != in.exemplar.height)
      throw RecipeError("--map " + m.name + "=" + m.path.string() + " is " + std::to_string(im.width) + "x" +
                        std::to_string(im.height) + " but the exemplar is " + std::to_string(in.exemplar.width) + "x" +
                        std::to_string(in.exemplar.height) + "; all maps must have the exemplar's size");
    if (im.channels > 4) throw RecipeError(m.path.string() + ": more than 4 channels");
    in.maps.push_back(std::move(im));
  }
  in.structureHash = checkHash(r.structure, r.structureHash);
  in.structure = structure::loadBinaryStructure(r.structure);
  if (in.structure.width != in.exemplar.width || in.structure.height != in.exemplar.height)
    throw RecipeError("--structure " + r.structure.string() + " is " + std::to_string(in.structure.width) + "x" +
                      std::to_string(in.structure.height) + " but the exemplar is " +
                      std::to_string(in.exemplar.width) + "x" + std::to_string(in.exemplar.height));
  return in;
}

ExemplarInput exemplarInput(const Recipe& r, const SessionInputs& in) {
  ExemplarInput ei;
  ei.maps.push_back({r.exemplar.filename().string(), in.exemplar, 1.0f});
  for (size_t i = 0; i < r.maps.size(); ++i) ei.maps.push_back({r.maps[i].path.filename().string(), in.maps[i], 1.0f});
  // The exemplar side of the distance code: the same function and parameters as the target side
  // (procedural_guidance.h), on the exact signed distance of the full-resolution structure.
  ei.guidance = exemplarGuidanceFromBinary(in.structure, r.code);
  ei.guidanceName = r.structure.filename().string();
  ei.distanceWeight = r.distanceWeight;
  ei.kCoherence = r.analysisKCoherence;
  ei.kCoherenceChecks = r.analysisKChecks;
  ei.levels = r.synth.levels;
  ei.initBlock = r.synth.initBlock;
  return ei;
}

ProceduralGuidanceSettings guidanceSettings(const Recipe& r) {
  ProceduralGuidanceSettings s;
  s.scale = r.scale;
  s.foregroundFraction = r.threshold;
  s.epsilon = r.epsilon;
  s.chi = float(r.chi);
  s.nLabels = r.nLabels;
  s.code = r.code;
  if (r.hasTransition() && !r.toSource.empty()) {
    s.transition = true;
    s.to = r.to;
    s.map = pptbf::transitionFromText(r.transition);
    // A threshold override (--threshold) sets both ends; else each file's own.
    s.foregroundFractionB = r.thresholdOverride ? r.threshold : double(r.to.threshold);
  }
  return s;
}

// ---- builder ----

Session::Builder& Session::Builder::exemplar(const fs::path& f) { r_.exemplar = absolutePath(f); return *this; }
Session::Builder& Session::Builder::structure(const fs::path& f) { r_.structure = absolutePath(f); return *this; }
Session::Builder& Session::Builder::map(const std::string& name, const fs::path& f) {
  static const std::regex kName("[A-Za-z0-9_-]{1,64}");
  if (!std::regex_match(name, kName))
    throw RecipeError("--map '" + name + "=" + f.string() + "': the name may use letters, digits, '_' and '-' only");
  if (kReservedNames.count(name))
    throw RecipeError("--map '" + name + "=" + f.string() + "': '" + name + "' is the name of an output spt writes itself");
  for (const RecipeMap& m : r_.maps)
    if (m.name == name) throw RecipeError("--map '" + name + "' given twice");
  r_.maps.push_back({name, absolutePath(f), ""});
  return *this;
}
Session::Builder& Session::Builder::preset(const std::string& name) {
  const io::PresetEntry* e = io::findPreset(name);
  if (!e) throw RecipeError("unknown preset '" + name + "' (spt presets list)");
  r_.paramsSource = "preset";
  r_.paramsName = e->name;
  r_.paramsText = e->text;
  r_.params = pptbf::parseParams(e->text, "preset " + std::string(e->name));
  if (!r_.thresholdOverride) r_.threshold = r_.params.threshold;
  return *this;
}
Session::Builder& Session::Builder::params(const fs::path& f) {
  r_.paramsSource = "file";
  r_.paramsName = absolutePath(f).string();
  r_.paramsText = io::readTextFile(f);
  r_.params = pptbf::loadParams(f.string());
  if (!r_.thresholdOverride) r_.threshold = r_.params.threshold;
  return *this;
}
Session::Builder& Session::Builder::transition(const std::string& mapText) {
  (void)pptbf::transitionFromText(mapText);  // checks it (TransitionError, one line)
  r_.transition = mapText;
  return *this;
}
Session::Builder& Session::Builder::toPreset(const std::string& name) {
  const io::PresetEntry* e = io::findPreset(name);
  if (!e) throw RecipeError("--to: unknown preset '" + name + "' (spt presets list)");
  r_.toSource = "preset";
  r_.toName = e->name;
  r_.toText = e->text;
  r_.to = pptbf::parseParams(e->text, "preset " + std::string(e->name));
  return *this;
}
Session::Builder& Session::Builder::toParams(const fs::path& f) {
  r_.toSource = "file";
  r_.toName = absolutePath(f).string();
  r_.toText = io::readTextFile(f);
  r_.to = pptbf::loadParams(f.string());
  return *this;
}
Session::Builder& Session::Builder::toExemplar(const fs::path& exemplar, const fs::path& structure) {
  r_.exemplarB = absolutePath(exemplar);
  r_.structureB = absolutePath(structure);
  return *this;
}
Session::Builder& Session::Builder::estimated(const std::string& text, const std::string& estimateJson, const fs::path& jsonFile) {
  r_.paramsSource = "estimate";
  r_.paramsName = absolutePath(jsonFile).string();
  r_.paramsText = text;
  r_.estimateJson = estimateJson;
  r_.params = pptbf::parseParams(text, "the estimated parameters");
  if (!r_.thresholdOverride) r_.threshold = r_.params.threshold;
  return *this;
}
Session::Builder& Session::Builder::size(int w, int h) {
  if (w < 1 || h < 1 || uint64_t(w) * uint64_t(h) > (uint64_t(1) << 30))
    throw RecipeError("--size " + std::to_string(w) + "x" + std::to_string(h) + ": 1 to 2^30 pixels (32768x32768)");
  r_.width = w;
  r_.height = h;
  return *this;
}
Session::Builder& Session::Builder::origin(int x, int y) {
  if (std::abs(x) > (1 << 28) || std::abs(y) > (1 << 28))
    throw RecipeError("--origin " + std::to_string(x) + "," + std::to_string(y) + ": within ±2^28 output pixels");
  r_.originX = x;
  r_.originY = y;
  return *this;
}
Session::Builder& Session::Builder::scale(double s) {
  if (!(s >= 1.0 / 512 && s <= 1024.0)) throw RecipeError("--scale " + std::to_string(s) + ": must be in [1/512, 1024]");
  r_.scale = quantizeScale(s);
  r_.scaleIsDefault = false;
  return *this;
}
Session::Builder& Session::Builder::threshold(double t) {
  if (!(t >= 0.0 && t <= 1.0)) throw RecipeError("--threshold " + std::to_string(t) + ": must be in [0, 1]");
  r_.threshold = t;
  r_.thresholdOverride = true;
  return *this;
}
Session::Builder& Session::Builder::chi(double c) {
  if (!(c >= 0.0 && c <= 1.0)) throw RecipeError("--chi " + std::to_string(c) + ": must be in [0, 1]");
  r_.chi = c;
  return *this;
}
Session::Builder& Session::Builder::epsilon(double e) {
  if (!(e >= 0.0 && e <= 0.5)) throw RecipeError("--epsilon " + std::to_string(e) + ": must be in [0, 0.5]");
  r_.epsilon = e;
  return *this;
}
Session::Builder& Session::Builder::seed(uint32_t s) { r_.synth.seed = s; return *this; }
Session::Builder& Session::Builder::tile(int t) {
  if (t < 64 || t > 4096) throw RecipeError("--tile " + std::to_string(t) + ": must be in 64..4096");
  r_.tile = t;
  return *this;
}
Session::Builder& Session::Builder::synthesis(const Params& p) {
  const uint32_t seed = r_.synth.seed;
  r_.synth = p;
  r_.synth.seed = seed;
  return *this;
}

std::unique_ptr<Session> Session::Builder::build(vk::Context& ctx) const {
  if (r_.exemplar.empty()) throw RecipeError("--exemplar FILE is required");
  if (r_.structure.empty()) throw RecipeError("--structure FILE is required (make one with `spt structure make`)");
  if (r_.paramsSource.empty()) throw RecipeError("no structure given: use --params FILE or --preset NAME");
  if (r_.width < 1) throw RecipeError("--size WxH is required");
  Recipe r = r_;
  SessionInputs in = loadInputs(r, false);
  r.exemplarHash = in.exemplarHash;
  r.structureHash = in.structureHash;
  for (size_t i = 0; i < r.maps.size(); ++i) r.maps[i].hash = in.mapHashes[i];
  if (r.scaleIsDefault) r.scale = defaultScale(in.exemplar.width);
  return std::make_unique<Session>(ctx, std::move(r), std::move(in));
}

// ---- session ----

Session::Session(vk::Context& ctx, Recipe recipe, SessionInputs in)
    : ctx_(ctx), recipe_(std::move(recipe)), in_(std::move(in)) {
  const double t0 = nowSeconds();
  // The analysis (host threads) and the guidance set-up (the PPTBF pipelines and the statistics
  // window: driver work on ctx) overlap; neither touches the other's data. The future's
  // destructor waits for the set-up even when the analysis throws.
  auto setUp = std::async(std::launch::async, [&] {
    const double t = nowSeconds();
    auto g = std::make_unique<ProceduralGuidance>(ctx_, recipe_.params, guidanceSettings(recipe_));
    guidanceS_ = nowSeconds() - t;
    return g;
  });
  exemplar_ = analyzeExemplar(exemplarInput(recipe_, in_), 2);
  analysisS_ = nowSeconds() - t0;
  guidance_ = setUp.get();
  prepareS_ = nowSeconds() - t0;
  synth_ = std::make_unique<Synthesizer>(ctx_, exemplar_, recipe_.synth);
}

Session::~Session() = default;

Rect Session::window() const { return Rect{recipe_.originX, recipe_.originY, recipe_.width, recipe_.height}; }

double Session::exemplarForegroundShare() const {
  size_t fg = 0;
  for (uint8_t v : in_.structure.data) fg += v != 0;
  return in_.structure.data.empty() ? 0.0 : double(fg) / double(in_.structure.data.size());
}

double Session::targetForegroundShare() const { return 1.0 - guidance_->threshold().backgroundRank(); }

std::string Session::mismatchWarning() const {
  const double e = exemplarForegroundShare(), t = targetForegroundShare();
  if (std::abs(e - t) <= kForegroundMismatch) return "";
  char buf[640];
  std::snprintf(buf, sizeof buf,
                "the exemplar structure %s is %.0f %% foreground but the target structure (%s %s, threshold %.2f) is "
                "%.0f %%: each part of the target is filled from the other class of the exemplar; make the exemplar's "
                "structure with its other class as foreground (spt structure make --invert, or --foreground "
                "bright|dark) or give --threshold %.2f",
                recipe_.structure.filename().c_str(), 100.0 * e, recipe_.paramsSource == "preset" ? "preset" : "file",
                recipe_.paramsName.c_str(), recipe_.threshold, 100.0 * t, e);
  return buf;
}

namespace {
// The target guidance of `window`, cut from the finest rect the synthesizer computed.
std::vector<glm::vec4> cutGuidance(const std::vector<glm::vec4>& g, const Rect& rect, const Rect& window) {
  std::vector<glm::vec4> out(size_t(window.area()));
  for (int y = 0; y < window.h; ++y)
    for (int x = 0; x < window.w; ++x)
      out[size_t(y) * window.w + x] = g[size_t(window.y0 - rect.y0 + y) * rect.w + (window.x0 - rect.x0 + x)];
  return out;
}
}  // namespace

SessionTile Session::run(const Rect& window, bool withMaps) {
  SessionTile out;
  runTiled(window, std::max(window.w, window.h), [&](const SessionTile& t) { out = t; }, true, withMaps, 1);
  return out;
}

void Session::runTiled(const Rect& window, int tile, const std::function<void(const SessionTile&)>& sink,
                       bool topRowsFirst, bool withMaps, int inFlight) {
  if (tile < 1) throw std::invalid_argument("synthesis: tile size must be positive");
  inFlight = std::max(1, inFlight);
  while (int(workspaces_.size()) < inFlight) workspaces_.push_back(std::make_unique<Synthesizer::Workspace>(*synth_));
  std::vector<Rect> tiles;
  const int tilesY = (window.h + tile - 1) / tile;
  for (int r = 0; r < tilesY; ++r) {
    const int ty = topRowsFirst ? tilesY - 1 - r : r;
    for (int x = 0; x < window.w; x += tile)
      tiles.push_back(Rect{window.x0 + x, window.y0 + ty * tile, std::min(tile, window.w - x),
                           std::min(tile, window.h - ty * tile)});
  }
  struct Pending {
    vk::Sequence seq;
    Synthesizer::Workspace* ws;
    Rect rect;
  };
  std::deque<Pending> pending;
  auto finishFront = [&] {
    Pending& p = pending.front();
    p.seq.wait();
    SessionTile t;
    t.rect = p.rect;
    t.result = p.ws->result();
    t.guidance = cutGuidance(p.ws->guidanceResult(), p.ws->finestRect(), p.rect);
    pending.pop_front();
    sink(t);
  };
  for (size_t i = 0; i < tiles.size(); ++i) {
    if (int(pending.size()) == inFlight) finishFront();
    Synthesizer::Workspace* ws = workspaces_[i % size_t(inFlight)].get();
    vk::Sequence seq(ctx_);
    synth_->record(seq, tiles[i], *guidance_, *ws, true, withMaps);
    seq.submit();
    pending.push_back(Pending{std::move(seq), ws, tiles[i]});
  }
  while (!pending.empty()) finishFront();
}

}  // namespace spt::synthesis
