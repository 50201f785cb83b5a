// The one exception type that sunlapse's libraries throw for bad input: bad
// files, bad specs, bad packs. The CLI turns it into one line and a non-zero
// exit. Broken preconditions (bugs) are asserts, not Errors.
#pragma once

#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <optional>
#include <stdexcept>
#include <string>

namespace sunlapse {

class Error : public std::runtime_error {
  public:
    using std::runtime_error::runtime_error;
};

// A number as a message shows it: the shortest of six significant digits
// ("0.45", "3", "1e-05"), where std::to_string writes "0.450000".
inline std::string format_number(double value) {
    char text[32];
    std::snprintf(text, sizeof text, "%g", value);
    return text;
}

// A number as a user types one on a command line: decimal digits, a sign, a
// point and an exponent, the whole text, finite. nullopt for anything else,
// which includes what strtod also takes: leading spaces, hexadecimal
// ("0x10" as 16), "inf" and "nan".
inline std::optional<double> parse_decimal(const std::string& text) {
    if (text.empty() || text.find_first_not_of("0123456789+-.eE") != std::string::npos)
        return std::nullopt;
    char* end = nullptr;
    const double value = std::strtod(text.c_str(), &end);
    if (*end != '\0' || !std::isfinite(value)) return std::nullopt;
    return value;
}

// C0 controls and DEL: what would break a message's one line or print as
// nothing (a camera named "View\x7fCamera" read as "ViewCamera"). Readers of
// text that reaches messages or file names (specs, manifests, packs) refuse it.
inline bool has_control_character(const std::string& text) {
    for (const char c : text) {
        const auto u = static_cast<unsigned char>(c);
        if (u < 0x20 || u == 0x7f) return true;
    }
    return false;
}

}  // namespace sunlapse
