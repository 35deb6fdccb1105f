// spt synth: a semi-procedural texture — the PPTBF structure (thresholded, with distance and
// χ guidance, rendered on the device at every pyramid level) filled with an exemplar's details.
//
//   spt synth --exemplar A.png [--map normal=N.png ...] --structure S.png (--params P | --preset X)
//             --size WxH [--origin X,Y] [--scale S] [--threshold T] [--chi C] [--epsilon E]
//             [--seed N] [--tile N] --out DIR
//   spt synth --recipe DIR/recipe.json --out DIR2          (re-runs a saved run exactly)
//
// Scale: the exemplar's structure and the PPTBF must have the same feature size in OUTPUT pixels.
// The published parameter files were fitted to structures 400 px across, i.e. one world unit =
// one exemplar pixel × (exemplar width / 400); so by default s = world units per output pixel =
// 400 / exemplar width (an output pixel = an exemplar pixel). --scale overrides it. s is rounded
// to a multiple of 1/512 (ProceduralGuidance: windows then agree bit for bit).
// --origin X,Y is in OUTPUT pixels (integers, y up): the output is the window [X, X+W) × [Y, Y+H)
// of the infinite texture; any window equals the same pixels cut from a larger one.
//
// DIR receives albedo.<ext> (the kind of file --exemplar is: 8/16-bit PNG, or float EXR),
// <name>.<ext> per --map, coords.exr (R = column, G = row of the exemplar pixel, 0-based, row 0 =
// the top row of the exemplar file; B = 0), structure.png (the target binary, white =
// foreground), band.png (white where χ is relaxed to 0) and recipe.json. Everything is written
// into a temporary directory beside DIR and moved into place only when all of it succeeded.
// Large outputs are computed tile by tile and streamed to the files in bands of rows, so memory
// stays bounded (the peak host memory is printed).
#include <sys/resource.h>
#include <unistd.h>

#include <nlohmann/json.hpp>

#include <cmath>
#include <cstdio>
#include <filesystem>
#include <future>
#include <fstream>
#include <memory>
#include <optional>
#include <chrono>
#include <regex>
#include <set>
#include <sstream>

#include "app/spt/cli_common.h"
#include "app/spt/commands.h"
#include "app/spt/params_source.h"
#include "app/spt/synth_job.h"
#include "engine/io/atomic_file.h"
#include "engine/io/image_io.h"
#include "engine/io/image_stream.h"
#include "engine/io/presets.h"
#include "engine/structure/exemplar_analysis.h"
#include "engine/synthesis/procedural_guidance.h"
#include "engine/synthesis/synthesizer.h"

namespace spt::cli {
namespace fs = std::filesystem;
using nlohmann::json;

const char* const kSptVersion = "0.1.0";

std::string fileHash(const fs::path& p) {
  std::ifstream f(p, std::ios::binary);
  if (!f) throw io::IoError(p.string() + ": cannot read");
  std::vector<uint8_t> bytes((std::istreambuf_iterator<char>(f)), std::istreambuf_iterator<char>());
  return textHash(std::string(bytes.begin(), bytes.end()));
}

std::string textHash(const std::string& s) {
  const uint64_t h = structure::fnv1a64(std::span<const uint8_t>(reinterpret_cast<const uint8_t*>(s.data()), s.size()));
  char buf[17];
  std::snprintf(buf, sizeof buf, "%016llx", (unsigned long long)h);
  return buf;
}

double defaultScale(int exemplarWidth) { return synthesis::quantizeScale(400.0 / exemplarWidth); }

OutputKind outputKindOf(const fs::path& input, const io::Image& im) {
  std::string ext = input.extension().string();
  for (char& c : ext) c = char(std::tolower(static_cast<unsigned char>(c)));
  if (ext == ".exr" || im.bitsPerChannel > 16) return {"exr", io::PixelType::F32};
  return {"png", im.bitsPerChannel == 16 ? io::PixelType::U16 : io::PixelType::U8};
}

namespace {

json synthParamsJson(const synthesis::Params& p) {
  return json{{"seed", p.seed},
              {"levels", p.levels},
              {"init_block", p.initBlock},
              {"init_candidates", p.initCandidates},
              {"passes_coarse", p.passesCoarse},
              {"passes_finest", p.passesFinest},
              {"jitter", p.jitter},
              {"jitter_finest", p.jitterFinest},
              {"random_samples", p.randomSamples},
              {"random_radius", p.randomRadius},
              {"random_penalty", p.randomPenalty},
              {"guidance_weight", p.guidanceWeight},
              {"label_weight", p.labelWeight},
              {"coherence_penalty", p.coherencePenalty},
              {"sign_weight", p.signWeight}};
}

// A recipe's number in [lo, hi], or a one-line error naming the file and field.
float rangedField(const json& j, const char* key, float lo, float hi, const fs::path& file) {
  const float v = j.at(key).get<float>();
  if (!(v >= lo && v <= hi))
    throw InputError(file.string() + ": synthesis." + key + " = " + j.at(key).dump() + " is outside [" +
                     json(lo).dump() + ", " + json(hi).dump() + "]");
  return v;
}

synthesis::Params synthParamsFrom(const json& j, const fs::path& file) {
  synthesis::Params p;
  p.seed = j.at("seed").get<uint32_t>();
  p.levels = j.at("levels").get<int>();
  p.initBlock = j.at("init_block").get<int>();
  p.initCandidates = j.at("init_candidates").get<int>();
  p.passesCoarse = j.at("passes_coarse").get<int>();
  p.passesFinest = j.at("passes_finest").get<int>();
  p.jitter = j.at("jitter").get<float>();
  p.jitterFinest = j.at("jitter_finest").get<float>();
  p.randomSamples = j.at("random_samples").get<int>();
  p.randomRadius = j.at("random_radius").get<int>();
  p.randomPenalty = j.at("random_penalty").get<float>();
  p.guidanceWeight = j.at("guidance_weight").get<float>();
  p.labelWeight = j.at("label_weight").get<float>();
  // Recipes written before these terms existed reproduce their run with the terms off.
  p.coherencePenalty = j.contains("coherence_penalty") ? rangedField(j, "coherence_penalty", 0, 8, file) : 0.0f;
  p.signWeight = j.contains("sign_weight") ? rangedField(j, "sign_weight", 0, 32, file) : 0.0f;
  return p;
}

fs::path absolute(const std::string& p) {
  std::error_code ec;
  fs::path a = fs::absolute(p, ec);
  a = ec ? fs::path(p) : a.lexically_normal();
  if (!a.has_filename() && a.has_parent_path()) a = a.parent_path();  // "dir/" → "dir"
  return a;
}

const std::set<std::string> kReservedNames{"albedo", "coords", "structure", "band", "recipe"};

}  // namespace

json SynthJob::toJson() const {
  json maps = json::array();
  for (const auto& m : this->maps) maps.push_back({{"name", m.name}, {"path", m.path.string()}, {"fnv1a64", m.hash}});
  json pptbf{{"source", paramsSource}, {"text", paramsText}, {"fnv1a64", textHash(paramsText)}};
  if (paramsSource == "preset") pptbf["name"] = paramsName;
  else pptbf["path"] = paramsName;
  return json{{"spt_version", kSptVersion},
              {"command", "synth"},
              {"exemplar", {{"path", exemplar.string()}, {"fnv1a64", exemplarHash}}},
              {"maps", maps},
              {"structure", {{"path", structure.string()}, {"fnv1a64", structureHash}}},
              {"pptbf", pptbf},
              {"size", {width, height}},
              {"origin", {originX, originY}},
              {"scale", scale},
              {"scale_is_default", scaleIsDefault},
              {"threshold", threshold},
              {"threshold_is_override", thresholdOverride},
              {"chi", chi},
              {"epsilon", epsilon},
              {"labels", nLabels},
              {"distance_code", {{"range", code.range}, {"power", code.power}}},
              {"tile", tile},
              {"synthesis", synthParamsJson(synth)}};
}

SynthJob SynthJob::fromRecipe(const fs::path& file) {
  const std::string text = io::readTextFile(file);
  json j;
  try {
    j = json::parse(text);
  } catch (const std::exception& e) {
    throw InputError(file.string() + ": not a JSON recipe (" + std::string(e.what()).substr(0, 80) + ")");
  }
  SynthJob job;
  try {
    if (j.at("command").get<std::string>() != "synth") throw InputError(file.string() + ": not a synth recipe");
    job.exemplar = j.at("exemplar").at("path").get<std::string>();
    job.exemplarHash = j.at("exemplar").at("fnv1a64").get<std::string>();
    for (const auto& m : j.at("maps"))
      job.maps.push_back({m.at("name").get<std::string>(), m.at("path").get<std::string>(), m.at("fnv1a64").get<std::string>()});
    job.structure = j.at("structure").at("path").get<std::string>();
    job.structureHash = j.at("structure").at("fnv1a64").get<std::string>();
    const json& p = j.at("pptbf");
    job.paramsSource = p.at("source").get<std::string>();
    job.paramsName = job.paramsSource == "preset" ? p.at("name").get<std::string>() : p.at("path").get<std::string>();
    job.paramsText = p.at("text").get<std::string>();
    if (textHash(job.paramsText) != p.at("fnv1a64").get<std::string>())
      throw InputError(file.string() + ": the PPTBF parameter text does not match its hash (edited recipe?)");
    job.params = pptbf::parseParams(job.paramsText, file.string() + " (pptbf text)");
    job.width = j.at("size").at(0).get<int>();
    job.height = j.at("size").at(1).get<int>();
    job.originX = j.at("origin").at(0).get<int>();
    job.originY = j.at("origin").at(1).get<int>();
    job.scale = j.at("scale").get<double>();
    job.scaleIsDefault = j.at("scale_is_default").get<bool>();
    job.threshold = j.at("threshold").get<double>();
    job.thresholdOverride = j.at("threshold_is_override").get<bool>();
    job.chi = j.at("chi").get<double>();
    job.epsilon = j.at("epsilon").get<double>();
    job.nLabels = j.at("labels").get<int>();
    job.code.range = j.at("distance_code").at("range").get<float>();
    job.code.power = j.at("distance_code").at("power").get<float>();
    job.tile = j.at("tile").get<int>();
    job.synth = synthParamsFrom(j.at("synthesis"), file);
  } catch (const json::exception& e) {
    throw InputError(file.string() + ": incomplete recipe (" + std::string(e.what()).substr(0, 120) + ")");
  }
  return job;
}

// Loads every input, checks everything a user can get wrong, one line each (InputError,
// io::IoError, std::invalid_argument → exit 2). No GPU work.
LoadedInputs loadInputs(const SynthJob& job, bool verifyHashes) {
  LoadedInputs in;
  auto checkHash = [&](const fs::path& p, const std::string& want) {
    const std::string h = fileHash(p);
    if (verifyHashes && h != want)
      throw InputError(p.string() + ": changed since the recipe was written (content hash " + h + ", recipe " + want + ")");
    return h;
  };
  in.exemplarHash = checkHash(job.exemplar, job.exemplarHash);
  in.exemplar = io::readImage(job.exemplar, size_t(structure::kMaxPixels));
  if (in.exemplar.channels > 4) throw InputError(job.exemplar.string() + ": more than 4 channels");
  if (std::min(in.exemplar.width, in.exemplar.height) < 8)
    throw InputError(job.exemplar.string() + ": " + std::to_string(in.exemplar.width) + "x" +
                     std::to_string(in.exemplar.height) + " is smaller than the 5x5 synthesis neighbourhood needs (at least 8x8)");
  for (const auto& m : job.maps) {
    in.mapHashes.push_back(checkHash(m.path, m.hash));
    io::Image im = io::readImage(m.path, size_t(structure::kMaxPixels));
    if (im.width != in.exemplar.width || im.height != in.exemplar.height)
      throw InputError("--map " + m.name + "=" + m.path.string() + " is " + std::to_string(im.width) + "x" +
                       std::to_string(im.height) + " but the exemplar is " + std::to_string(in.exemplar.width) + "x" +
                       std::to_string(in.exemplar.height) + "; all maps must have the exemplar's size");
    if (im.channels > 4) throw InputError(m.path.string() + ": more than 4 channels");
    in.maps.push_back(std::move(im));
  }
  in.structureHash = checkHash(job.structure, job.structureHash);
  in.structure = structure::loadBinaryStructure(job.structure);
  if (in.structure.width != in.exemplar.width || in.structure.height != in.exemplar.height)
    throw InputError("--structure " + job.structure.string() + " is " + std::to_string(in.structure.width) + "x" +
                     std::to_string(in.structure.height) + " but the exemplar is " +
                     std::to_string(in.exemplar.width) + "x" + std::to_string(in.exemplar.height));
  return in;
}

synthesis::ExemplarInput exemplarInput(const SynthJob& job, const LoadedInputs& in) {
  synthesis::ExemplarInput ei;
  ei.maps.push_back({job.exemplar.filename().string(), in.exemplar, 1.0f});
  for (size_t i = 0; i < job.maps.size(); ++i) ei.maps.push_back({job.maps[i].path.filename().string(), in.maps[i], 1.0f});
  // The exemplar side of the distance code: the same function and parameters as the target side
  // (procedural_guidance.h), on the exact signed distance of the full-resolution structure.
  ei.guidance = synthesis::exemplarGuidanceFromBinary(in.structure, job.code);
  ei.guidanceName = job.structure.filename().string();
  ei.levels = job.synth.levels;
  ei.initBlock = job.synth.initBlock;
  return ei;
}

synthesis::ProceduralGuidanceSettings guidanceSettings(const SynthJob& job) {
  synthesis::ProceduralGuidanceSettings s;
  s.scale = job.scale;
  s.foregroundFraction = job.threshold;
  s.epsilon = job.epsilon;
  s.chi = float(job.chi);
  s.nLabels = job.nLabels;
  s.code = job.code;
  return s;
}

namespace {

struct SynthArgs {
  ParamsSource source;
  std::string exemplar, structure, size, origin = "0,0", scale, threshold, chi = "1", epsilon = "0.02",
                                       seed = "1", tile = "1024", out, recipe;
  std::vector<std::string> maps;
};

SynthJob jobFromArgs(const SynthArgs& a) {
  SynthJob job;
  if (a.exemplar.empty()) throw InputError("--exemplar FILE is required");
  if (a.structure.empty()) throw InputError("--structure FILE is required (make one with `spt structure make`)");
  if (a.size.empty()) throw InputError("--size WxH is required");
  job.exemplar = absolute(a.exemplar);
  job.structure = absolute(a.structure);
  std::set<std::string> names;
  static const std::regex kName("[A-Za-z0-9_-]{1,64}");
  for (const std::string& m : a.maps) {
    const size_t eq = m.find('=');
    if (eq == std::string::npos || eq == 0 || eq + 1 == m.size())
      throw InputError("--map '" + m + "': must be NAME=FILE, e.g. normal=normal.png");
    const std::string name = m.substr(0, eq);
    if (!std::regex_match(name, kName))
      throw InputError("--map '" + m + "': the name may use letters, digits, '_' and '-' only");
    if (kReservedNames.count(name)) throw InputError("--map '" + m + "': '" + name + "' is the name of an output spt writes itself");
    if (!names.insert(name).second) throw InputError("--map '" + name + "' given twice");
    job.maps.push_back({name, absolute(m.substr(eq + 1)), ""});
  }
  job.params = a.source.load();
  if (!a.source.preset.empty()) {
    const io::PresetEntry* e = io::findPreset(a.source.preset);
    job.paramsSource = "preset";
    job.paramsName = e->name;
    job.paramsText = e->text;
  } else {
    job.paramsSource = "file";
    job.paramsName = absolute(a.source.paramsFile).string();
    job.paramsText = io::readTextFile(a.source.paramsFile);
  }
  const Size2 size = parseSize(a.size, "--size");
  job.width = size.width;
  job.height = size.height;
  if (uint64_t(job.width) * job.height > (uint64_t(1) << 30))
    throw InputError("--size " + a.size + ": more than 2^30 pixels (32768x32768) is not supported");
  const Vec2d o = parsePair(a.origin, "--origin");
  if (o.x != std::floor(o.x) || o.y != std::floor(o.y) || std::abs(o.x) > (1 << 28) || std::abs(o.y) > (1 << 28))
    throw InputError("--origin " + a.origin + ": must be two integers (output pixels) within ±2^28");
  job.originX = int(o.x);
  job.originY = int(o.y);
  if (!a.scale.empty()) {
    job.scale = synthesis::quantizeScale(parseNumber(a.scale, "--scale", 1.0 / 512, 1024.0));
    job.scaleIsDefault = false;
  }
  if (!a.threshold.empty()) {
    job.threshold = parseNumber(a.threshold, "--threshold", 0.0, 1.0);
    job.thresholdOverride = true;
  } else {
    job.threshold = job.params.threshold;
  }
  job.chi = parseNumber(a.chi, "--chi", 0.0, 1.0);
  job.epsilon = parseNumber(a.epsilon, "--epsilon", 0.0, 0.5);
  job.synth.seed = uint32_t(parseNumber(a.seed, "--seed", 0, 4294967295.0));
  if (double(job.synth.seed) != parseNumber(a.seed, "--seed", 0, 4294967295.0))
    throw InputError("--seed " + a.seed + ": must be an integer");
  job.tile = int(parseNumber(a.tile, "--tile", 64, 4096));
  return job;
}

// The output directory: written through a temporary directory beside it.
void checkOutDir(const fs::path& dir, const SynthJob& job) {
  std::error_code ec;
  if (fs::exists(dir, ec) && !fs::is_directory(dir, ec))
    throw InputError("--out " + dir.string() + ": exists and is not a directory");
  const fs::path parent = absolute(dir.string()).parent_path();
  if (!fs::is_directory(parent, ec)) throw InputError("--out " + dir.string() + ": its parent directory " + parent.string() + " does not exist");
  if (::access(parent.c_str(), W_OK) != 0) throw InputError("--out " + dir.string() + ": " + parent.string() + " is not writable");
  if (fs::exists(dir, ec) && ::access(dir.c_str(), W_OK) != 0) throw InputError("--out " + dir.string() + ": not writable");
}

class TempDir {
 public:
  explicit TempDir(const fs::path& target) {
    const fs::path abs = absolute(target.string());
    path_ = abs.parent_path() / ("." + abs.filename().string() + ".tmp-" + std::to_string(::getpid()));
    std::error_code ec;
    fs::remove_all(path_, ec);
    if (!fs::create_directory(path_, ec)) throw io::IoError(path_.string() + ": cannot create the temporary output directory");
  }
  ~TempDir() {
    std::error_code ec;
    if (!path_.empty()) fs::remove_all(path_, ec);
  }
  const fs::path& path() const { return path_; }
  // Moves everything into `target` (renames the directory when target does not exist).
  void commit(const fs::path& target) {
    std::error_code ec;
    if (!fs::exists(target, ec)) {
      fs::rename(path_, target, ec);
      if (!ec) {
        path_.clear();
        return;
      }
      fs::create_directories(target, ec);
    }
    for (const auto& e : fs::directory_iterator(path_)) {
      fs::rename(e.path(), target / e.path().filename(), ec);
      if (ec) throw io::IoError((target / e.path().filename()).string() + ": cannot move into place");
    }
  }

 private:
  fs::path path_;
};

double peakRssMiB() {
  rusage u{};
  getrusage(RUSAGE_SELF, &u);
  return double(u.ru_maxrss) / 1024.0;
}

void runSynth(const SynthArgs& a, const Globals& g, CLI::App* cmd) {
  if (a.out.empty()) throw InputError("--out DIR is required");
  SynthJob job;
  const bool fromRecipe = !a.recipe.empty();
  if (fromRecipe) {
    for (const char* opt : {"--exemplar", "--map", "--structure", "--params", "--preset", "--size", "--origin", "--scale",
                            "--threshold", "--chi", "--epsilon", "--seed", "--tile"})
      if (cmd->count(opt) > 0) throw InputError(std::string("--recipe re-runs a saved run exactly; ") + opt + " cannot be combined with it");
    job = SynthJob::fromRecipe(a.recipe);
  } else {
    job = jobFromArgs(a);
  }
  checkOutDir(a.out, job);
  LoadedInputs in = loadInputs(job, fromRecipe);
  job.exemplarHash = in.exemplarHash;
  job.structureHash = in.structureHash;
  for (size_t i = 0; i < job.maps.size(); ++i) job.maps[i].hash = in.mapHashes[i];
  if (job.scaleIsDefault && !fromRecipe) job.scale = defaultScale(in.exemplar.width);

  // Host memory: one band of tile rows per output file (floats) + one tile's result + the inputs.
  const int W = job.width, H = job.height;
  const int band = std::min(job.tile, H);
  int totalChannels = in.exemplar.channels;
  for (const auto& m : in.maps) totalChannels += m.channels;
  const uint64_t bandBytes = uint64_t(band) * W * 4 * (totalChannels + 3 + 2);
  const uint64_t tileBytes = uint64_t(job.tile + 64) * (job.tile + 64) * (8 + 16 * (1 + in.maps.size()) + 16 * 2);
  checkMemoryBudget(bandBytes + tileBytes + uint64_t(in.exemplar.width) * in.exemplar.height * 400,
                    "a " + std::to_string(W) + "x" + std::to_string(H) + " synthesis");

  const double t0 = nowSeconds();
  job.synth.levels = 0;  // automatic (recorded as the analysis's level count below)
  vk::Context ctx(contextOptions(g));
  PreparedSynthesis prepared = prepareSynthesis(ctx, job, in);
  const auto& ex = prepared.exemplar;
  synthesis::ProceduralGuidance& guide = *prepared.guidance;
  synthesis::Params sp = job.synth;
  synthesis::Synthesizer syn(ctx, ex, sp);

  TempDir tmp(a.out);
  const OutputKind albedoKind = outputKindOf(job.exemplar, in.exemplar);
  struct Out {
    std::string file;
    int channels;
    io::PixelType type;
    std::unique_ptr<io::ImageStreamWriter> writer;
    std::vector<float> band;
  };
  std::vector<Out> outs;
  auto addOut = [&](const std::string& file, int channels, io::PixelType type) {
    Out o{file, channels, type, std::make_unique<io::ImageStreamWriter>(tmp.path() / file, W, H, channels, type), {}};
    o.band.resize(size_t(band) * W * channels);
    outs.push_back(std::move(o));
  };
  addOut("albedo." + albedoKind.ext, in.exemplar.channels, albedoKind.type);
  for (size_t i = 0; i < job.maps.size(); ++i) {
    const OutputKind k = outputKindOf(job.maps[i].path, in.maps[i]);
    addOut(job.maps[i].name + "." + k.ext, in.maps[i].channels, k.type);
  }
  const size_t coordsOut = outs.size();
  addOut("coords.exr", 3, io::PixelType::F32);
  addOut("structure.png", 1, io::PixelType::U8);
  addOut("band.png", 1, io::PixelType::U8);
  const size_t nMaps = 1 + job.maps.size();

  {
    // Never overwrite an input with an output.
    const fs::path absDir = absolute(a.out);
    std::vector<fs::path> inputs{job.exemplar, job.structure};
    for (const auto& m : job.maps) inputs.push_back(m.path);
    if (job.paramsSource == "file") inputs.push_back(job.paramsName);
    for (const Out& o : outs)
      for (const fs::path& p : inputs)
        if (absDir / o.file == p) throw InputError("--out " + a.out + ": would overwrite the input " + p.string());
  }
  const int tilesX = (W + job.tile - 1) / job.tile, tilesY = (H + job.tile - 1) / job.tile;
  Progress bar("synth", uint64_t(tilesX) * tilesY, g.quiet);
  // Bands of tile rows from the TOP of the window down (file order), tiles left to right: the
  // same tiles as Synthesizer::synthesizeTiled, in the order the files need them.
  for (int ty = tilesY - 1; ty >= 0; --ty) {
    const int y0 = job.originY + ty * job.tile, th = std::min(job.tile, H - ty * job.tile);
    for (int tx = 0; tx < tilesX; ++tx) {
      const synthesis::Rect t{job.originX + tx * job.tile, y0, std::min(job.tile, W - tx * job.tile), th};
      const synthesis::SynthesisResult r = syn.synthesize(t, guide, true);
      // The finest level's guidance of this tile, for structure.png and band.png: the level-0
      // rect the synthesizer asked for (cached: no PPTBF evaluation), cut to the tile.
      const synthesis::Rect r0 = synthesis::planLevels(t, syn.params(), syn.levels())[0].rect;
      const std::vector<glm::vec4> g0 = guide.read(0, r0);
      for (int y = 0; y < t.h; ++y) {
        const int bandRow = t.h - 1 - y;  // file order inside the band
        for (int x = 0; x < t.w; ++x) {
          const size_t src = size_t(y) * t.w + x;
          const size_t col = size_t(tx) * job.tile + x;
          for (size_t m = 0; m < nMaps; ++m) {
            Out& o = outs[m];
            const glm::vec4 v = r.maps[m][src];
            float* d = &o.band[(size_t(bandRow) * W + col) * o.channels];
            if (o.channels == 1) d[0] = v.r;
            else if (o.channels == 2) { d[0] = v.r; d[1] = v.a; }
            else for (int c = 0; c < o.channels; ++c) d[c] = v[c];
          }
          const glm::ivec2 f = synthesis::fileCoordinate(r.coords[src], ex->height);
          float* c = &outs[coordsOut].band[(size_t(bandRow) * W + col) * 3];
          c[0] = float(f.x);
          c[1] = float(f.y);
          c[2] = 0.0f;
          const glm::vec4 gv = g0[size_t(t.y0 - r0.y0 + y) * r0.w + (t.x0 - r0.x0 + x)];
          outs[coordsOut + 1].band[size_t(bandRow) * W + col] = gv.x > 0.0f ? 1.0f : 0.0f;
          outs[coordsOut + 2].band[size_t(bandRow) * W + col] = gv.z == 0.0f ? 1.0f : 0.0f;
        }
      }
      bar.advance();
    }
    for (Out& o : outs) o.writer->writeRows(th, o.band.data());
  }
  bar.finish();
  for (Out& o : outs) o.writer->finish();
  job.synth.levels = 0;
  json recipe = job.toJson();
  io::writeTextFile(tmp.path() / "recipe.json", recipe.dump(2) + "\n");
  tmp.commit(a.out);
  if (!g.quiet)
    std::fprintf(stderr, "spt: synthesized %dx%d (%d levels, scale %.6g) from %dx%d on %s in %.2f s; peak host memory %.0f MiB; wrote %s\n",
                 W, H, ex->levels, job.scale, ex->width, ex->height, ctx.deviceName().c_str(), nowSeconds() - t0,
                 peakRssMiB(), a.out.c_str());
}

}  // namespace

PreparedSynthesis prepareSynthesis(vk::Context& ctx, const SynthJob& job, const LoadedInputs& in) {
  PreparedSynthesis p;
  const double t0 = nowSeconds();
  // The future's destructor waits for the set-up even when the analysis throws.
  auto setUp = std::async(std::launch::async, [&] {
    const double t = nowSeconds();
    auto g = std::make_unique<synthesis::ProceduralGuidance>(ctx, job.params, guidanceSettings(job));
    p.guidanceSeconds = nowSeconds() - t;
    return g;
  });
  p.exemplar = synthesis::analyzeExemplar(exemplarInput(job, in), 2);
  p.analysisSeconds = nowSeconds() - t0;
  p.guidance = setUp.get();
  p.wallSeconds = nowSeconds() - t0;
  return p;
}

double nowSeconds() {
  using namespace std::chrono;
  return duration<double>(steady_clock::now().time_since_epoch()).count();
}

void addSynthCommand(CLI::App& app, Globals& g) {
  auto a = std::make_shared<SynthArgs>();
  auto* cmd = app.add_subcommand("synth", "Semi-procedural texture: the PPTBF structure filled with an exemplar's details");
  cmd->add_option("--exemplar", a->exemplar, "Exemplar colour image (PNG 8/16-bit or EXR); albedo.<ext> is the same kind");
  cmd->add_option("--map", a->maps, "Another exemplar map NAME=FILE (normal, roughness, ...), same size; repeatable");
  cmd->add_option("--structure", a->structure, "The exemplar's binary structure (white = foreground), same size");
  a->source.addOptions(*cmd);
  cmd->add_option("--size", a->size, "Output size WxH");
  cmd->add_option("--origin", a->origin, "Output window origin X,Y in output pixels (integers, y up)")->capture_default_str();
  cmd->add_option("--scale", a->scale,
                  "World units per output pixel (default 400 / exemplar width: the published files were fitted at 400 px across)");
  cmd->add_option("--threshold", a->threshold, "Override the params' threshold (foreground fraction in [0,1])");
  cmd->add_option("--chi", a->chi, "Guidance weight chi in [0,1] outside the epsilon band")->capture_default_str();
  cmd->add_option("--epsilon", a->epsilon, "Half-width of the band around the threshold where chi = 0 (fraction of the PPTBF values)")
      ->capture_default_str();
  cmd->add_option("--seed", a->seed, "Random seed")->capture_default_str();
  cmd->add_option("--tile", a->tile, "Tile size for large outputs (64..4096; tiles never change the pixels)")->capture_default_str();
  cmd->add_option("--out", a->out, "Output directory");
  cmd->add_option("--recipe", a->recipe, "Re-run a saved DIR/recipe.json exactly (only --out may be given with it)");
  cmd->callback([a, &g, cmd] { runSynth(*a, g, cmd); });
}

}  // namespace spt::cli
