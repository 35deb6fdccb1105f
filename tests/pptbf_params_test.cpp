// Parameter files (docs/pptbf-spec.md §1): parsing, strict validation, round trip, fuzzing.
#include <gtest/gtest.h>

#include <algorithm>
#include <bit>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <random>
#include <string>

#include "engine/pptbf/params.h"

namespace fs = std::filesystem;
using namespace spt::pptbf;

namespace {
const char* kStones =
    "0.617\r\n0 0.83 55 0.03 1.19 0.02 0.64 1.5 2 4 0 2 1 0.62 0.6 1 2 0 0 1 3 2 0.2 0 0 0.1 0 0\r\n";

std::string errorOf(const std::string& text) {
    try {
        parseParams(text, "stones.txt");
    } catch (const ParamsError& e) {
        return e.what();
    }
    return "";
}
}  // namespace

TEST(PptbfParams, ParsesCrlfAndLfAndAccessors) {
    const Params a = parseParams(kStones, "stones.txt");
    std::string lf = kStones;
    lf.erase(std::remove(lf.begin(), lf.end(), '\r'), lf.end());
    EXPECT_EQ(a, parseParams(lf, "stones.txt"));
    EXPECT_EQ(a.threshold, 0.617f);
    EXPECT_EQ(a.tilingType(), 0);
    EXPECT_EQ(a.resolution(), 55);
    EXPECT_EQ(a.windowShape(), 2);
    EXPECT_EQ(a.featureMaxKernels(), 3);
    EXPECT_EQ(a.p[1], 0.83f);
    EXPECT_EQ(a.rotationRadians(), static_cast<float>(static_cast<double>(0.03f) * 3.14159265358979323846));
}

TEST(PptbfParams, AllPublishedFilesLoadAndRoundTrip) {
    int n = 0;
    for (const auto& cls : fs::directory_iterator(fs::path(SPT_SOURCE_DIR) / "presets")) {
        if (!cls.is_directory()) continue;
        for (const auto& f : fs::directory_iterator(cls.path())) {
            if (f.path().extension() != ".txt") continue;
            const Params p = loadParams(f.path());
            const Params q = parseParams(p.toText(), "roundtrip");
            for (int i = 0; i < kParamCount; ++i) EXPECT_EQ(std::bit_cast<uint32_t>(p.p[i]), std::bit_cast<uint32_t>(q.p[i]));
            EXPECT_EQ(p, q) << f.path();
            ++n;
        }
    }
    EXPECT_EQ(n, 147);
}

TEST(PptbfParams, StrictValidationMessages) {
    auto with = [](int idx, const std::string& v) {
        std::string line2;
        const Params p = parseParams(kStones, "x");
        for (int i = 0; i < kParamCount; ++i) {
            char buf[32];
            std::snprintf(buf, sizeof buf, "%.9g", static_cast<double>(p.p[i]));
            line2 += (i ? " " : "") + (i == idx ? v : std::string(buf));
        }
        return "0.5\n" + line2 + "\n";
    };
    EXPECT_EQ(errorOf(with(8, "4.5")), "stones.txt: p[8] window shape = 4.5: must be an integer in 0..3");
    EXPECT_EQ(errorOf(with(20, "21")), "stones.txt: p[20] max nb kernels = 21: must be an integer in 0..20");
    EXPECT_EQ(errorOf(with(11, "0")), "stones.txt: p[11] window norm = 0: must be in [0.1, 3]");
    EXPECT_EQ(errorOf(with(14, "0")), "stones.txt: p[14] window sigwcell = 0: must be in (0, 100]");
    EXPECT_EQ(errorOf(with(2, "0")), "stones.txt: p[2] resolution = 0: must be an integer in 1..100000");
    EXPECT_EQ(errorOf(with(3, "abc")), "stones.txt: p[3] rotation: 'abc' is not a decimal number");
    EXPECT_EQ(errorOf(with(3, "nan")), "stones.txt: p[3] rotation: 'nan' is not a decimal number");
    EXPECT_EQ(errorOf(with(3, "inf")), "stones.txt: p[3] rotation: 'inf' is not a decimal number");
    EXPECT_EQ(errorOf(with(3, "1e50")), "stones.txt: p[3] rotation = 1e50: out of the f32 range");
    EXPECT_EQ(errorOf(with(3, "0.5x")), "stones.txt: p[3] rotation: '0.5x' is not a decimal number");
    EXPECT_EQ(errorOf(""), "stones.txt: empty parameter file (expected a threshold line and 28 values)");
    EXPECT_EQ(errorOf(" \r\n\n"), "stones.txt: empty parameter file (expected a threshold line and 28 values)");
    EXPECT_EQ(errorOf("0.5\n"), "stones.txt: line 2 is missing (expected 28 values p[0]..p[27])");
    EXPECT_EQ(errorOf("0.5 1\n1 2\n"), "stones.txt: line 1 must hold exactly one value (the threshold), found 2");
    EXPECT_EQ(errorOf("1.5" + std::string(kStones).substr(5)), "stones.txt: threshold = 1.5: must be in [0, 1]");
    EXPECT_EQ(errorOf("0.5\n0 0 1\n"), "stones.txt: line 2 holds 3 values, expected 28 (missing p[3] rotation)");
    EXPECT_NE(errorOf(with(27, "0 7")).find("expected exactly 28"), std::string::npos);
    EXPECT_NE(errorOf(std::string(kStones) + "1 2 3\n").find("unexpected content on line 3"), std::string::npos);
    EXPECT_EQ(errorOf(with(3, "+0.25")), "");  // istream >> float accepts a leading '+'
    EXPECT_EQ(errorOf(with(3, ".25")), "");
}

TEST(PptbfParams, LoadErrors) {
    auto msg = [](const fs::path& p) {
        try {
            loadParams(p);
        } catch (const ParamsError& e) {
            return std::string(e.what());
        }
        return std::string();
    };
    const fs::path dir = fs::temp_directory_path() / "spt_params_test";
    fs::create_directories(dir);
    EXPECT_EQ(msg(dir / "missing.txt"), (dir / "missing.txt").string() + ": no such file");
    EXPECT_EQ(msg(dir), dir.string() + ": is a directory, expected a parameter file");
    {
        std::ofstream(dir / "ok.txt") << kStones;
    }
    EXPECT_EQ(msg(dir / "ok.txt"), "");
    fs::remove_all(dir);
}

// Random byte strings and mutated valid files never crash: they parse or throw ParamsError.
TEST(PptbfParams, FuzzNeverCrashes) {
    std::mt19937 rng(42);
    const std::string alphabet = "0123456789.-+eE \t\r\n abcxnaif\x01\xff";
    int parsed = 0, rejected = 0;
    for (int it = 0; it < 20000; ++it) {
        std::string s;
        if (it % 2 == 0) {
            const int n = rng() % 200;
            for (int k = 0; k < n; ++k)
                s += (it % 4 == 0) ? static_cast<char>(rng() & 0xff) : alphabet[rng() % alphabet.size()];
        } else {
            s = kStones;
            const int edits = 1 + rng() % 4;
            for (int e = 0; e < edits; ++e) {
                const size_t pos = rng() % (s.size() + 1);
                switch (rng() % 3) {
                    case 0: s.insert(pos, 1, alphabet[rng() % alphabet.size()]); break;
                    case 1: if (pos < s.size()) s.erase(pos, 1); break;
                    default: if (pos < s.size()) s[pos] = alphabet[rng() % alphabet.size()]; break;
                }
            }
        }
        try {
            const Params p = parseParams(s, "fuzz");
            EXPECT_EQ(p, parseParams(p.toText(), "fuzz"));
            ++parsed;
        } catch (const ParamsError& e) {
            EXPECT_EQ(std::string(e.what()).find('\n'), std::string::npos);
            ++rejected;
        }
    }
    EXPECT_GT(parsed, 100);
    EXPECT_GT(rejected, 100);
}
