#include "engine/synthesis/recipe.h"
#include "engine/pptbf/transition.h"

#include <nlohmann/json.hpp>

#include <cstdio>
#include <fstream>
#include <functional>
#include <iterator>

#include "spt_version.h"
#include "engine/io/atomic_file.h"
#include "engine/structure/exemplar_analysis.h"
#include "engine/synthesis/procedural_guidance.h"

namespace spt::synthesis {
namespace fs = std::filesystem;
using nlohmann::json;

std::string fileHash(const fs::path& p) {
  std::ifstream f(p, std::ios::binary);
  if (!f) throw io::IoError(p.string() + ": cannot read");
  const std::string bytes((std::istreambuf_iterator<char>(f)), std::istreambuf_iterator<char>());
  return textHash(bytes);
}

std::string textHash(const std::string& s) {
  const uint64_t h = structure::fnv1a64(std::span<const uint8_t>(reinterpret_cast<const uint8_t*>(s.data()), s.size()));
  char buf[17];
  std::snprintf(buf, sizeof buf, "%016llx", (unsigned long long)h);
  return buf;
}

double defaultScale(int exemplarWidth) { return quantizeScale(400.0 / exemplarWidth); }

namespace {

// One synthesis::Params member: its JSON name, its allowed range, whether older recipes lack it
// and the value those runs used, and how to read and write it.
struct ParamField {
  const char* name;
  double lo, hi;
  bool integer;
  bool optional;     // absent in older recipes
  double absent;     // the value those runs used
  std::function<double(const Params&)> get;
  std::function<void(Params&, double)> set;
};

template <class T>
ParamField field(const char* name, T Params::*m, double lo, double hi, bool optional = false, double absent = 0) {
  return ParamField{name, lo, hi, std::is_integral_v<T>, optional, absent,
                    [m](const Params& p) { return double(p.*m); }, [m](Params& p, double v) { p.*m = T(v); }};
}
template <>
ParamField field(const char* name, bool Params::*m, double lo, double hi, bool optional, double absent) {
  return ParamField{name, lo, hi, true, optional, absent, [m](const Params& p) { return p.*m ? 1.0 : 0.0; },
                    [m](Params& p, double v) { p.*m = v != 0.0; }};
}

const std::vector<ParamField>& paramFields() {
  static const std::vector<ParamField> f = {
      field("seed", &Params::seed, 0, 4294967295.0),
      field("levels", &Params::levels, 0, 16),
      field("init_block", &Params::initBlock, 1, 64),
      field("init_candidates", &Params::initCandidates, 1, 4096),
      field("jitter", &Params::jitter, 0, 1),
      field("jitter_finest", &Params::jitterFinest, 0, 1),
      field("random_samples", &Params::randomSamples, 0, 16),
      field("random_radius", &Params::randomRadius, 1, 4096),
      field("random_penalty", &Params::randomPenalty, 0, 2),
      field("guidance_weight", &Params::guidanceWeight, 0, 16),
      field("label_weight", &Params::labelWeight, 0, 4),
      // Terms added later: older recipes ran without them (coherence, sign) or with the values
      // that were fixed then (k-coherence off, its penalty 0.5, one guidance weight everywhere).
      field("coherence_penalty", &Params::coherencePenalty, 0, 8, true, 0.0),
      field("sign_weight", &Params::signWeight, 0, 32, true, 0.0),
      field("k_coherence", &Params::kCoherence, 0, 8, true, 0.0),
      field("k_coherence_penalty", &Params::kCoherencePenalty, 0, 2, true, 0.5),
      field("guidance_weight_finest", &Params::guidanceWeightFinest, -1, 16, true, -1.0),
      field("sign_weight_finest", &Params::signWeightFinest, -1, 32, true, -1.0),
      // Coordinates kept in each level's valid region (no border smears); older runs clamped.
      field("valid_region", &Params::validRegion, 0, 1, true, 0.0),
  };
  return f;
}

json synthParamsJson(const Params& p) {
  json j = json::object();
  j["passes"] = p.passSchedule;
  for (const ParamField& f : paramFields()) {
    const double v = f.get(p);
    if (f.integer) j[f.name] = (long long)v;
    else j[f.name] = float(v);
  }
  return j;
}

// A number in [lo, hi] (an integer if asked), or a one-line error naming the file and field.
double number(const json& v, const std::string& name, double lo, double hi, bool integer, const std::string& file) {
  if (!v.is_number()) throw RecipeError(file + ": " + name + " = " + v.dump() + " is not a number");
  const double d = v.get<double>();
  if (!(d >= lo && d <= hi) || (integer && d != std::floor(d)))
    throw RecipeError(file + ": " + name + " = " + v.dump() + " is outside [" + json(lo).dump() + ", " + json(hi).dump() +
                      "]" + (integer ? " or not an integer" : ""));
  return d;
}
double ranged(const json& j, const std::string& key, double lo, double hi, bool integer, const std::string& file,
              const std::string& prefix) {
  return number(j.at(key), prefix + key, lo, hi, integer, file);
}

// The correction passes per level: `passes` (a list from the finest level, the last entry for every
// coarser one), or, in recipes from before it, `passes_finest` and `passes_coarse`.
std::vector<int> passScheduleFrom(const json& j, const std::string& file) {
  std::vector<int> s;
  if (j.contains("passes")) {
    const json& a = j.at("passes");
    if (!a.is_array() || a.empty() || a.size() > 16)
      throw RecipeError(file + ": synthesis.passes = " + a.dump() + " is not a list of 1 to 16 pass counts");
    for (size_t i = 0; i < a.size(); ++i)
      s.push_back(int(number(a[i], "synthesis.passes[" + std::to_string(i) + "]", 0, kMaxPasses, true, file)));
    return s;
  }
  for (const char* key : {"passes_finest", "passes_coarse"}) {
    if (!j.contains(key)) throw RecipeError(file + ": synthesis.passes is missing");
    s.push_back(int(ranged(j, key, 0, kMaxPasses, true, file, "synthesis.")));
  }
  return s;
}

Params synthParamsFrom(const json& j, const std::string& file) {
  Params p;
  p.passSchedule = passScheduleFrom(j, file);
  for (const ParamField& f : paramFields()) {
    if (!j.contains(f.name)) {
      if (!f.optional) throw RecipeError(file + ": synthesis." + f.name + " is missing");
      f.set(p, f.absent);
      continue;
    }
    f.set(p, ranged(j, f.name, f.lo, f.hi, f.integer, file, "synthesis."));
  }
  return p;
}

}  // namespace

json Recipe::toJson() const {
  json maps = json::array();
  for (const auto& m : this->maps) maps.push_back({{"name", m.name}, {"path", m.path.string()}, {"fnv1a64", m.hash}});
  json pptbf{{"source", paramsSource}, {"text", paramsText}, {"fnv1a64", textHash(paramsText)}};
  if (paramsSource == "preset") pptbf["name"] = paramsName;
  else pptbf["path"] = paramsName;
  if (paramsSource == "estimate") pptbf["estimate"] = json::parse(estimateJson);
  json tr = nullptr;
  if (hasTransition()) {
    tr = json{{"map", transition}};
    if (!toSource.empty())
      tr["to"] = {{"source", toSource}, {toSource == "preset" ? "name" : "path", toName}, {"text", toText},
                  {"fnv1a64", textHash(toText)}};
    if (!exemplarB.empty())
      tr["to_exemplar"] = {{"path", exemplarB.string()}, {"fnv1a64", exemplarBHash},
                           {"structure", structureB.string()}, {"structure_fnv1a64", structureBHash}};
  }
  json out = json{{"spt_version", SPT_VERSION},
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
              {"analysis", {{"distance_weight", distanceWeight}, {"k_coherence", analysisKCoherence},
                            {"k_coherence_checks", analysisKChecks}}},
              {"synthesis", synthParamsJson(synth)}};
  if (hasTransition()) out["transition"] = tr;
  return out;
}

Recipe Recipe::materialB() const {
  Recipe b = *this;
  b.exemplar = exemplarB;
  b.exemplarHash = exemplarBHash;
  b.structure = structureB;
  b.structureHash = structureBHash;
  b.maps.clear();
  b.exemplarB.clear();
  b.structureB.clear();
  b.scaleIsDefault = false;  // A's scale: the two materials share the structure
  return b;
}

Recipe Recipe::fromJson(const json& j, const std::string& file) {
  Recipe r;
  try {
    if (j.at("command").get<std::string>() != "synth") throw RecipeError(file + ": not a synth recipe");
    r.exemplar = j.at("exemplar").at("path").get<std::string>();
    r.exemplarHash = j.at("exemplar").at("fnv1a64").get<std::string>();
    for (const auto& m : j.at("maps"))
      r.maps.push_back({m.at("name").get<std::string>(), m.at("path").get<std::string>(), m.at("fnv1a64").get<std::string>()});
    r.structure = j.at("structure").at("path").get<std::string>();
    r.structureHash = j.at("structure").at("fnv1a64").get<std::string>();
    const json& p = j.at("pptbf");
    r.paramsSource = p.at("source").get<std::string>();
    r.paramsName = r.paramsSource == "preset" ? p.at("name").get<std::string>() : p.at("path").get<std::string>();
    r.paramsText = p.at("text").get<std::string>();
    if (textHash(r.paramsText) != p.at("fnv1a64").get<std::string>())
      throw RecipeError(file + ": the PPTBF parameter text does not match its hash (edited recipe?)");
    r.params = pptbf::parseParams(r.paramsText, file + " (pptbf text)");
    if (r.paramsSource == "estimate") r.estimateJson = p.at("estimate").dump();
    else if (r.paramsSource != "preset" && r.paramsSource != "file")
      throw RecipeError(file + ": pptbf.source = \"" + r.paramsSource + "\": must be preset, file or estimate");
    r.width = int(number(j.at("size").at(0), "size[0]", 1, 65536, true, file));
    r.height = int(number(j.at("size").at(1), "size[1]", 1, 65536, true, file));
    r.originX = int(number(j.at("origin").at(0), "origin[0]", -(1 << 28), 1 << 28, true, file));
    r.originY = int(number(j.at("origin").at(1), "origin[1]", -(1 << 28), 1 << 28, true, file));
    r.scale = ranged(j, "scale", 1.0 / 512, 1024, false, file, "");
    if (quantizeScale(r.scale) != r.scale)
      throw RecipeError(file + ": scale = " + j.at("scale").dump() + " is not a multiple of 1/512");
    r.scaleIsDefault = j.at("scale_is_default").get<bool>();
    r.threshold = ranged(j, "threshold", 0, 1, false, file, "");
    r.thresholdOverride = j.at("threshold_is_override").get<bool>();
    r.chi = ranged(j, "chi", 0, 1, false, file, "");
    r.epsilon = ranged(j, "epsilon", 0, 0.5, false, file, "");
    r.nLabels = int(ranged(j, "labels", 1, 65535, true, file, ""));
    r.code.range = float(ranged(j.at("distance_code"), "range", 1e-3, 1e6, false, file, "distance_code."));
    r.code.power = float(ranged(j.at("distance_code"), "power", 1e-3, 16, false, file, "distance_code."));
    r.tile = int(ranged(j, "tile", 64, 4096, true, file, ""));
    if (j.contains("analysis")) {  // older recipes: the analysis options every run had then
      const json& a = j.at("analysis");
      r.distanceWeight = float(ranged(a, "distance_weight", 0, 16, false, file, "analysis."));
      r.analysisKCoherence = int(ranged(a, "k_coherence", 0, 8, true, file, "analysis."));
      r.analysisKChecks = int(ranged(a, "k_coherence_checks", 1, 4096, true, file, "analysis."));
    }
    r.synth = synthParamsFrom(j.at("synthesis"), file);
    if (j.contains("transition")) {  // older recipes: no transition
      const json& t = j.at("transition");
      r.transition = t.at("map").get<std::string>();
      try {
        (void)pptbf::transitionFromText(r.transition);
      } catch (const std::exception& e) {
        throw RecipeError(file + ": transition.map: " + e.what());
      }
      if (t.contains("to")) {
        const json& to = t.at("to");
        r.toSource = to.at("source").get<std::string>();
        if (r.toSource != "preset" && r.toSource != "file")
          throw RecipeError(file + ": transition.to.source = \"" + r.toSource + "\": must be preset or file");
        r.toName = to.at(r.toSource == "preset" ? "name" : "path").get<std::string>();
        r.toText = to.at("text").get<std::string>();
        if (textHash(r.toText) != to.at("fnv1a64").get<std::string>())
          throw RecipeError(file + ": the parameter text of transition.to does not match its hash (edited recipe?)");
        r.to = pptbf::parseParams(r.toText, file + " (transition.to text)");
      }
      if (t.contains("to_exemplar")) {
        const json& e = t.at("to_exemplar");
        r.exemplarB = e.at("path").get<std::string>();
        r.exemplarBHash = e.at("fnv1a64").get<std::string>();
        r.structureB = e.at("structure").get<std::string>();
        r.structureBHash = e.at("structure_fnv1a64").get<std::string>();
      }
    }
  } catch (const json::exception& e) {
    throw RecipeError(file + ": incomplete recipe (" + std::string(e.what()).substr(0, 120) + ")");
  }
  return r;
}

Recipe Recipe::load(const fs::path& file) {
  const std::string text = io::readTextFile(file);
  json j;
  try {
    j = json::parse(text);
  } catch (const std::exception& e) {
    throw RecipeError(file.string() + ": not a JSON recipe (" + std::string(e.what()).substr(0, 80) + ")");
  }
  return fromJson(j, file.string());
}

}  // namespace spt::synthesis
