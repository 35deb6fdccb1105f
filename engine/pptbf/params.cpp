#include "engine/pptbf/params.h"

#include <charconv>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <sstream>
#include <system_error>
#include <vector>

namespace spt::pptbf {
namespace {

constexpr double kPi = 3.14159265358979323846;

// §1.2. Ranges: the documented range, widened where the published files go beyond it
// (observed column) and narrowed where REF is undefined (Jmax ≤ 20, norms > 0, σ > 0).
constexpr ParamInfo kInfo[kParamCount] = {
    {"tiling type", true, 0, 17, false},
    {"jittering", false, 0, 1, false},
    {"resolution", true, 1, 100000, false},
    {"rotation", false, -2, 2, false},
    {"aspect ratio", false, 0.01f, 10, false},
    {"distortion base amplitude", false, 0, 1, false},
    {"distortion amplitude gain", false, 0, 4, false},
    {"distortion frequency", false, 0, 16, false},
    {"window shape", true, 0, 3, false},
    {"window arity", false, 2, 10, false},
    {"window larp", false, 0, 1, false},
    {"window norm", false, 0.1f, 3, false},
    {"window smoothness", false, 0, 3, false},
    {"window blend", false, 0, 1, false},
    {"window sigwcell", false, 0, 100, true},
    {"feature bombing", true, 0, 5, false},  // 5: constant feature with phase (spec §6.3)
    {"feature norm", false, 0.1f, 3, false},
    {"feature winfeatcorrel", false, 0, 1, false},
    {"feature aniso", false, 0, 10, false},
    {"min nb kernels", true, 0, 20, false},
    {"max nb kernels", true, 0, 20, false},
    {"sigcos", false, 0, 100, false},
    {"sigcosvar", false, 0, 10, false},
    {"frequency", true, 0, 64, false},
    {"phase shift", false, 0, 4, false},
    {"thickness", false, 0, 10, false},
    {"curvature", false, 0, 1, false},
    {"orientation", false, 0, 2, false},
};

std::string fmtValue(float v) {
    char buf[40];
    std::snprintf(buf, sizeof buf, "%.9g", static_cast<double>(v));
    return buf;
}
std::string fmtBound(float v) {
    char buf[40];
    std::snprintf(buf, sizeof buf, "%g", static_cast<double>(v));
    return buf;
}

// A token shown in a one-line message: printable ASCII only, at most 24 characters.
std::string showToken(std::string_view t) {
    std::string out;
    for (char c : t.substr(0, 24)) {
        unsigned char u = static_cast<unsigned char>(c);
        if (u >= 0x20 && u < 0x7f) {
            out += c;
        } else {
            char buf[8];
            std::snprintf(buf, sizeof buf, "\\x%02x", u);
            out += buf;
        }
    }
    if (t.size() > 24) out += "...";
    return out;
}

[[noreturn]] void fail(std::string_view source, const std::string& what) {
    throw ParamsError(std::string(source) + ": " + what);
}

std::string fieldName(int index) {
    return "p[" + std::to_string(index) + "] " + kInfo[index].name;
}

bool isSpace(char c) {
    return c == ' ' || c == '\t' || c == '\v' || c == '\f' || c == '\r';
}

std::vector<std::string_view> tokens(std::string_view line) {
    std::vector<std::string_view> out;
    size_t i = 0;
    while (i < line.size()) {
        while (i < line.size() && isSpace(line[i])) ++i;
        size_t b = i;
        while (i < line.size() && !isSpace(line[i])) ++i;
        if (i > b) out.push_back(line.substr(b, i - b));
    }
    return out;
}

// Decimal → nearest f32, like istream >> float (strtof): optional sign, digits, point, exponent.
// Rejects anything else (hex, "inf", "nan", trailing garbage) and values that overflow f32.
float parseNumber(std::string_view tok, std::string_view source, const std::string& field) {
    std::string_view body = tok;
    bool neg = false;
    if (!body.empty() && (body[0] == '+' || body[0] == '-')) {
        neg = body[0] == '-';
        body.remove_prefix(1);
    }
    bool okChars = !body.empty() && (std::isdigit(static_cast<unsigned char>(body[0])) || body[0] == '.');
    float v = 0.0f;
    if (okChars) {
        auto [ptr, ec] = std::from_chars(body.data(), body.data() + body.size(), v,
                                         std::chars_format::general);
        if (ec == std::errc::result_out_of_range)
            fail(source, field + " = " + showToken(tok) + ": out of the f32 range");
        okChars = ec == std::errc() && ptr == body.data() + body.size();
    }
    if (!okChars) fail(source, field + ": '" + showToken(tok) + "' is not a decimal number");
    if (!std::isfinite(v)) fail(source, field + " = " + showToken(tok) + ": must be finite");
    return neg ? -v : v;
}

}  // namespace

const ParamInfo& paramInfo(int index) {
    if (index < 0 || index >= kParamCount) throw std::out_of_range("paramInfo: index");
    return kInfo[index];
}

float Params::rotationRadians() const { return static_cast<float>(static_cast<double>(p[3]) * kPi); }
float Params::featurePhaseRadians() const {
    return static_cast<float>((static_cast<double>(p[24]) * kPi) * 0.5);
}
float Params::featureOrientationRadians() const {
    return static_cast<float>(static_cast<double>(p[27]) * kPi);
}

std::string Params::toText() const {
    std::string s = fmtValue(threshold) + "\n";
    for (int i = 0; i < kParamCount; ++i) {
        if (i) s += ' ';
        s += fmtValue(p[i]);
    }
    s += '\n';
    return s;
}

void Params::validate(std::string_view source) const {
    if (!std::isfinite(threshold) || threshold < 0.0f || threshold > 1.0f)
        fail(source, "threshold = " + fmtValue(threshold) + ": must be in [0, 1]");
    for (int i = 0; i < kParamCount; ++i) {
        const ParamInfo& info = kInfo[i];
        float v = p[i];
        std::string head = fieldName(i) + " = " + fmtValue(v) + ": ";
        if (!std::isfinite(v)) fail(source, head + "must be finite");
        if (info.isInteger) {
            if (v != std::trunc(v) || v < info.lo || v > info.hi)
                fail(source, head + "must be an integer in " + fmtBound(info.lo) + ".." + fmtBound(info.hi));
        } else if ((info.loOpen ? !(v > info.lo) : !(v >= info.lo)) || !(v <= info.hi)) {
            fail(source, head + "must be in " + std::string(info.loOpen ? "(" : "[") + fmtBound(info.lo) +
                             ", " + fmtBound(info.hi) + "]");
        }
    }
}

Params parseParams(std::string_view text, std::string_view source) {
    // Split into lines on '\n'; '\r' is whitespace, so CRLF and LF both work.
    std::vector<std::string_view> lines;
    size_t b = 0;
    for (size_t i = 0; i <= text.size(); ++i) {
        if (i == text.size() || text[i] == '\n') {
            lines.push_back(text.substr(b, i - b));
            b = i + 1;
        }
    }
    bool blank = true;
    for (char c : text) blank = blank && (isSpace(c) || c == '\n');
    if (blank) fail(source, "empty parameter file (expected a threshold line and 28 values)");
    auto l1 = tokens(lines[0]);
    if (l1.size() != 1)
        fail(source, "line 1 must hold exactly one value (the threshold), found " + std::to_string(l1.size()));
    Params out;
    out.threshold = parseNumber(l1[0], source, "threshold");
    if (lines.size() < 2 || tokens(lines[1]).empty())
        fail(source, "line 2 is missing (expected 28 values p[0]..p[27])");
    auto l2 = tokens(lines[1]);
    if (l2.size() < static_cast<size_t>(kParamCount))
        fail(source, "line 2 holds " + std::to_string(l2.size()) + " values, expected 28 (missing " +
                         fieldName(static_cast<int>(l2.size())) + ")");
    if (l2.size() > static_cast<size_t>(kParamCount))
        fail(source, "line 2 holds " + std::to_string(l2.size()) +
                         " values, expected exactly 28 (the reference ignores extras; spt rejects them)");
    for (int i = 0; i < kParamCount; ++i) out.p[i] = parseNumber(l2[i], source, fieldName(i));
    for (size_t i = 2; i < lines.size(); ++i)
        if (!tokens(lines[i]).empty())
            fail(source, "unexpected content on line " + std::to_string(i + 1) + " (the format has two lines)");
    out.validate(source);
    return out;
}

Params loadParams(const std::filesystem::path& path) {
    const std::string name = path.string();
    std::error_code ec;
    auto st = std::filesystem::status(path, ec);
    if (ec || !std::filesystem::exists(st)) fail(name, "no such file");
    if (std::filesystem::is_directory(st)) fail(name, "is a directory, expected a parameter file");
    std::ifstream in(path, std::ios::binary);
    if (!in) fail(name, "cannot be opened for reading");
    std::ostringstream ss;
    ss << in.rdbuf();
    if (in.bad()) fail(name, "read error");
    std::string text = ss.str();
    if (text.size() > (1u << 20)) fail(name, "too large for a parameter file (over 1 MiB)");
    return parseParams(text, name);
}

}  // namespace spt::pptbf
