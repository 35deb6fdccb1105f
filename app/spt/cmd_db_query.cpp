// spt db index | query | eval: the FLANN index of a structure database, nearest records of a
// structure, retrieval accuracy on held-out samples (docs/estimator.md).
#include <chrono>
#include <cinttypes>
#include <cstdio>
#include <iostream>
#include <nlohmann/json.hpp>

#include "app/spt/bench_common.h"
#include "app/spt/cmd_db.h"
#include "engine/io/atomic_file.h"
#include "engine/io/image_io.h"
#include "estimator/database.h"
#include "estimator/eval.h"
#include "estimator/index.h"
#include "estimator/query.h"
#include "estimator/sampler.h"

namespace spt::cli {
namespace {

double msSince(std::chrono::steady_clock::time_point t0) {
  return std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
}

nlohmann::json matchJson(const estimator::Match& m) {
  return {{"record", m.record},
          {"sample", m.sample},
          {"level", m.level},
          {"threshold", m.levelFraction},
          {"distance", m.distance},
          {"downsampling", m.factor},
          {"scale", m.scale},
          {"query_coverage", m.queryCoverage},
          {"params", m.params.toText()},
          {"database_window", {{"origin", {m.window.ox, m.window.oy}}, {"size", m.window.width}, {"scale", m.window.scale}}}};
}

}  // namespace

void addDbQueryCommands(CLI::App& db, Globals& g) {
  // ---- index ----
  struct IndexArgs {
    std::string db;
    int trees = estimator::kDefaultTrees;
    unsigned seed = 1;
  };
  auto ia = std::make_shared<IndexArgs>();
  auto* index = db.add_subcommand("index", "Build the FLANN index (randomized kd-trees) and save it beside the database as DB.flann");
  index->add_option("DB", ia->db, "Database file")->required();
  index->add_option("--trees", ia->trees, "Randomized kd-trees")->capture_default_str();
  index->add_option("--seed", ia->seed, "FLANN's random seed (the trees' split choices)")->capture_default_str();
  index->callback([ia, &g] {
    dbGuard([&] {
      if (ia->trees < 1 || ia->trees > 64) throw InputError("--trees " + std::to_string(ia->trees) + ": must be in 1..64");
      const auto t0 = std::chrono::steady_clock::now();
      const estimator::Database d = estimator::Database::load(ia->db);
      const std::filesystem::path out = estimator::StructureIndex::pathFor(ia->db);
      io::checkWritable(out, {ia->db});
      const double loadMs = msSince(t0);
      const auto t1 = std::chrono::steady_clock::now();
      const estimator::StructureIndex ix = estimator::StructureIndex::build(d, ia->trees, ia->seed);
      const double buildMs = msSince(t1);
      ix.save(out);
      if (!g.quiet)
        std::fprintf(stderr, "%s: %zu records, %d dimensions, %d kd-trees (database read %.0f ms, index built %.0f ms)\n",
                     out.c_str(), ix.size(), ix.dim(), ix.trees(), loadMs, buildMs);
    });
  });

  // ---- query ----
  struct QueryArgs {
    std::string db, structure;
    int k = 10, checks = estimator::kDefaultChecks;
    std::string factors;
    bool json = false;
  };
  auto qa = std::make_shared<QueryArgs>();
  auto* query = db.add_subcommand("query", "The database records nearest to a binary structure (white = foreground), with their parameters");
  query->add_option("--db", qa->db, "Database file (its index DB.flann is used when present; default: the default database)");
  query->add_option("--structure", qa->structure, "Binary structure image")->required();
  query->add_option("--k", qa->k, "Matches")->capture_default_str();
  query->add_option("--checks", qa->checks, "FLANN search budget (leaves visited)")->capture_default_str();
  query->add_option("--downsample", qa->factors,
                    "Comma-separated downsampling factors to query (default: 1, 2, 4, ... while the short side stays >= 64)");
  query->add_flag("--json", qa->json, "JSON on stdout");
  query->callback([qa, &g] {
    dbGuard([&] {
      if (qa->k < 1 || qa->k > 1000) throw InputError("--k " + std::to_string(qa->k) + ": must be in 1..1000");
      if (qa->checks < 1) throw InputError("--checks: must be positive");
      estimator::QueryOptions o;
      o.k = qa->k;
      o.checks = qa->checks;
      if (!qa->factors.empty()) o.factors = parseIntList(qa->factors, "--downsample", 1, 64);
      const io::Image image = io::readImage(qa->structure, size_t(1) << 26);
      const estimator::PackedImage s = estimator::binaryFromImage(image);
      for (int f : o.factors)
        if (s.width / f < 8 || s.height / f < 8)
          throw InputError("--downsample " + std::to_string(f) + ": " + qa->structure + " would be smaller than 8x8");
      uint64_t tilePixels = 0;
      for (const estimator::Tile& t : estimator::tilesFor(s.width, s.height, estimator::kImageSize))
        tilePixels += uint64_t(t.width) * t.height;
      if (tilePixels > (uint64_t(1) << 23))
        throw InputError(qa->structure + ": " + std::to_string(s.width) + "x" + std::to_string(s.height) +
                         " is too large to describe (at most about 2048x2048): downsample it first");
      qa->db = databaseOrDefault(qa->db);
      const auto t0 = std::chrono::steady_clock::now();
      const estimator::Database d = estimator::Database::load(qa->db);
      const estimator::StructureIndex ix = estimator::StructureIndex::loadOrBuild(d, qa->db, g.quiet);
      const double loadMs = msSince(t0);
      vk::Context ctx(contextOptions(g));
      const auto t1 = std::chrono::steady_clock::now();
      const std::vector<estimator::Match> matches = estimator::queryStructure(ctx, d, ix, s, o);
      const double queryMs = msSince(t1);
      if (qa->json) {
        nlohmann::json j = {{"database", qa->db}, {"structure", qa->structure}, {"width", s.width}, {"height", s.height},
                            {"load_ms", loadMs}, {"query_ms", queryMs}, {"matches", nlohmann::json::array()}};
        for (const auto& m : matches) j["matches"].push_back(matchJson(m));
        std::cout << j.dump(2) << "\n";
        return;
      }
      std::printf("%s (%dx%d): %zu nearest of %zu records (database and index %.0f ms, query %.0f ms)\n",
                  qa->structure.c_str(), s.width, s.height, matches.size(), ix.size(), loadMs, queryMs);
      for (const auto& m : matches) {
        std::printf("#%-4" PRIu64 " distance %.4f  sample %u at %.0f %%, downsampled x%d (scale %.4g world units/pixel)\n",
                    uint64_t(&m - matches.data() + 1), m.distance, m.sample, 100.0 * m.levelFraction, m.factor, m.scale);
        std::printf("%s", m.params.toText().c_str());
      }
    });
  });

  // ---- eval ----
  struct EvalArgs {
    std::string db, json;
    int queries = 200, k = 10, checks = estimator::kDefaultChecks;
  };
  auto ea = std::make_shared<EvalArgs>();
  auto* eval = db.add_subcommand("eval", "Retrieval accuracy: held-out samples at a random offset, queried; top-1/top-10 hit rates");
  eval->add_option("--db", ea->db, "Database file (default: the default database)");
  eval->add_option("--queries", ea->queries, "Held-out samples")->capture_default_str();
  eval->add_option("--k", ea->k, "Matches per query")->capture_default_str();
  eval->add_option("--checks", ea->checks, "FLANN search budget")->capture_default_str();
  eval->add_option("--json", ea->json, "Write the report (with every query) as JSON");
  eval->callback([ea, &g] {
    dbGuard([&] {
      if (ea->queries < 1 || ea->queries > 100000) throw InputError("--queries: must be in 1..100000");
      if (ea->k < 1 || ea->k > 100) throw InputError("--k: must be in 1..100");
      if (!ea->json.empty()) io::checkWritable(ea->json);
      ea->db = databaseOrDefault(ea->db);
      const estimator::Database d = estimator::Database::load(ea->db);
      const estimator::StructureIndex ix = estimator::StructureIndex::loadOrBuild(d, ea->db, g.quiet);
      vk::Context ctx(contextOptions(g));
      estimator::EvalOptions o;
      o.queries = ea->queries;
      o.k = ea->k;
      o.checks = ea->checks;
      RateProgress bar("db eval", "renders", g.quiet);
      const auto t0 = std::chrono::steady_clock::now();
      const estimator::EvalReport r = estimator::evaluate(ctx, d, ix, o, [&](uint64_t a, uint64_t b) { bar.update(a, b); });
      bar.finish();
      const double seconds = msSince(t0) / 1000;
      std::printf("%s: descriptor %s, %zu indexed records, %d held-out queries, k = %d\n", ea->db.c_str(),
                  d.design().name.c_str(), ix.size(), r.queries, r.k);
      std::printf("  hit threshold tau = %.4f (90th percentile of the same parameters elsewhere; mean %.4f)\n", r.tau,
                  r.meanSelf);
      std::printf("  top-1 hit rate %.1f %%, top-10 hit rate %.1f %%\n", 100 * r.top1, 100 * r.top10);
      std::printf("  strict (tau = %.4f, the median): top-1 %.1f %%, top-10 %.1f %%; median top-1 distance %.4f\n",
                  r.tauStrict, 100 * r.top1Strict, 100 * r.top10Strict, r.medianTop1);
      std::printf("  mean structure distance: top-1 %.4f, best of top-%d %.4f, a random record %.4f\n", r.meanTop1, r.k,
                  r.meanBestOfK, r.meanRandom);
      std::printf("  FLANN top-1 = exact nearest neighbour: %.1f %%, %.3f ms per query (%d checks); eval %.0f s\n",
                  100 * r.exactTop1Rate, r.queryMs, o.checks, seconds);
      if (!ea->json.empty()) {
        nlohmann::json q = nlohmann::json::array();
        for (const auto& e : r.perQuery)
          q.push_back({{"sample", e.sample}, {"level", e.level}, {"records", e.records}, {"descriptor_distance", e.descriptorDistance},
                       {"structure_distance", e.distance}, {"self", e.self}, {"random", e.random}, {"exact_top1", e.exactTop1}});
        nlohmann::json j = {{"database", ea->db}, {"descriptor", d.design().name}, {"records", ix.size()},
                            {"queries", r.queries}, {"k", r.k}, {"tau", r.tau}, {"top1", r.top1}, {"top10", r.top10},
                            {"tau_strict", r.tauStrict}, {"top1_strict", r.top1Strict}, {"top10_strict", r.top10Strict},
                            {"median_top1", r.medianTop1},
                            {"mean_top1", r.meanTop1}, {"mean_best_of_k", r.meanBestOfK}, {"mean_self", r.meanSelf},
                            {"mean_random", r.meanRandom}, {"exact_top1_rate", r.exactTop1Rate},
                            {"query_ms", r.queryMs}, {"checks", o.checks}, {"seconds", seconds},
                            {"device", ctx.driverDescription()}, {"per_query", q}};
        io::writeTextFile(ea->json, j.dump(1) + "\n");
      }
    });
  });
}

}  // namespace spt::cli
