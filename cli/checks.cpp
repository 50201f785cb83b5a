// The option checks of verbs.h, and the one check every option gets: a value
// that is present but empty ("-o ''", "--minute ''") is refused, where CLI11
// would read it as 0 or as no path.
#include <cerrno>
#include <cmath>
#include <cstdlib>
#include <optional>

#include "sunlapse/error.h"
#include "verbs.h"

namespace sunlapse::cli {

namespace {

std::string got(const std::string& text) {
    return ", got '" + text + "'";
}

// Decimal text only: strtol and strtod alone would also take leading
// spaces, hexadecimal ("0x10" as 16), "inf" and "nan".
bool decimal_text(const std::string& text, bool fraction) {
    if (text.empty()) return false;
    for (const char c : text)
        if (!((c >= '0' && c <= '9') || c == '-' || c == '+' ||
              (fraction && (c == '.' || c == 'e' || c == 'E'))))
            return false;
    return true;
}

// A number of the whole text, or nullopt.
std::optional<double> parsed_number(const std::string& text) {
    if (!decimal_text(text, true)) return std::nullopt;
    char* end = nullptr;
    const double value = std::strtod(text.c_str(), &end);
    if (*end != '\0' || !std::isfinite(value)) return std::nullopt;
    return value;
}

}  // namespace

CLI::Validator whole_number(long least, long most) {
    // kNoLimit is the int options' own limit: above it, the range is named.
    const std::string from = "from " + std::to_string(least) + " to " + std::to_string(most);
    const std::string range = most == kNoLimit ? ">= " + std::to_string(least) : from;
    return CLI::Validator(
        [least, most, range, from](std::string& text) -> std::string {
            char* end = nullptr;
            errno = 0;
            const long value = std::strtol(text.c_str(), &end, 10);
            if (!decimal_text(text, false) || *end != '\0' || errno != 0 || value < least)
                return "must be a whole number " + range + got(text);
            if (value > most) return "must be a whole number " + from + got(text);
            return {};
        },
        most == kNoLimit ? "at least " + std::to_string(least)
                         : "in [" + std::to_string(least) + ", " + std::to_string(most) + "]",
        "whole_number");
}

CLI::Validator finite_number(double least, double most) {
    const std::string range = "from " + format_number(least) + " to " + format_number(most);
    return CLI::Validator(
        [least, most, range](std::string& text) -> std::string {
            const std::optional<double> value = parsed_number(text);
            if (!value || *value < least || *value > most)
                return "must be a number " + range + got(text);
            return {};
        },
        "in [" + format_number(least) + ", " + format_number(most) + "]", "finite_number");
}

CLI::Validator decimal_number() {
    return CLI::Validator(
        [](std::string& text) -> std::string {
            return parsed_number(text) ? std::string() : "must be a finite number" + got(text);
        },
        "number", "decimal_number");
}

CLI::Validator positive_number(double most) {
    const std::string range = "above 0 and at most " + format_number(most);
    return CLI::Validator(
        [most, range](std::string& text) -> std::string {
            const std::optional<double> value = parsed_number(text);
            if (!value || !(*value > 0) || *value > most)
                return "must be a number " + range + got(text);
            return {};
        },
        "in (0, " + format_number(most) + "]", "positive_number");
}

}  // namespace sunlapse::cli
