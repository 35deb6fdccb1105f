#pragma once
// PPTBF parameters: the 28-value text format of the reference (docs/pptbf-spec.md §1).
#include <array>
#include <filesystem>
#include <stdexcept>
#include <string>
#include <string_view>

namespace spt::pptbf {

// One-line error: "<source>: p[8] window shape = 4.5: must be an integer in 0..3".
class ParamsError : public std::runtime_error {
public:
    using std::runtime_error::runtime_error;
};

inline constexpr int kParamCount = 28;

// Description of one parameter for validation and messages (§1.2). Ranges accept all 147
// published files; see paramInfo() for the table.
struct ParamInfo {
    const char* name;  // e.g. "window shape"
    bool isInteger;    // integer-typed (0, 2, 8, 15, 19, 20, 23): the value must have no fraction
    float lo, hi;      // allowed closed range [lo, hi] ...
    bool loOpen;       // ... except that lo itself is excluded when loOpen (e.g. norms > 0)
};
const ParamInfo& paramInfo(int index);  // 0..27

struct Params {
    float threshold = 0.5f;        // line 1: foreground fraction in [0, 1] (§7.2)
    std::array<float, kParamCount> p{};  // line 2: p[0] .. p[27] as parsed f32

    // Typed accessors (§1.2 "host -> uniform"): integers by truncation toward zero.
    int tilingType() const { return static_cast<int>(p[0]); }
    float jitter() const { return p[1]; }
    int resolution() const { return static_cast<int>(p[2]); }
    float rotation() const { return p[3]; }  // in units of π
    float rotationRadians() const;            // α = f32(double(p3)·π)
    float aspectRatio() const { return p[4]; }  // rescalex
    float turbulenceAmplitude() const { return p[5]; }  // A0
    float turbulenceGain() const { return p[6]; }       // Gt
    float turbulenceFrequency() const { return p[7]; }  // Ft
    int windowShape() const { return static_cast<int>(p[8]); }
    float windowArity() const { return p[9]; }
    float windowLarp() const { return p[10]; }
    float windowNorm() const { return p[11]; }
    float windowSmoothness() const { return p[12]; }
    float windowBlend() const { return p[13]; }
    float windowSigwcell() const { return p[14]; }
    int featureMixture() const { return static_cast<int>(p[15]); }  // "feature bombing"
    float featureNorm() const { return p[16]; }
    float featureWinfeatcorrel() const { return p[17]; }
    float featureAniso() const { return p[18]; }
    int featureMinKernels() const { return static_cast<int>(p[19]); }
    int featureMaxKernels() const { return static_cast<int>(p[20]); }
    float featureSigcos() const { return p[21]; }
    float featureSigcosvar() const { return p[22]; }
    int featureFrequency() const { return static_cast<int>(p[23]); }
    float featurePhase() const { return p[24]; }  // in units of π/2
    float featurePhaseRadians() const;           // φ0 = f32((double(p24)·π)·0.5)
    float featureThickness() const { return p[25]; }
    float featureCurvature() const { return p[26]; }
    float featureOrientation() const { return p[27]; }  // in units of π
    float featureOrientationRadians() const;            // θ = f32(double(p27)·π)

    // Same two-line format (LF), every value with %.9g: parseParams(toText()) == *this exactly.
    std::string toText() const;

    // Throws ParamsError (one line, naming `sourceName`) for the first invalid value.
    void validate(std::string_view sourceName) const;

    bool operator==(const Params&) const = default;
};

// Parse the two-line text (CRLF or LF). Strict: exactly one value on line 1, exactly 28 on
// line 2 (REF ignores extra tokens; spt rejects them), nothing but whitespace after line 2,
// every token a finite decimal number, every value in its range (validate()).
Params parseParams(std::string_view text, std::string_view sourceName);
// Reads and parses a file; clear errors for a missing file, a directory, an unreadable file.
Params loadParams(const std::filesystem::path& path);

}  // namespace spt::pptbf
