// The option checks of verbs.h, and the one check every option gets: a value
// that is present but empty ("-o ''", "--minute ''") is refused, where CLI11
// would read it as 0 or as no path.
#include <cerrno>
#include <cmath>
#include <cstdlib>

#include "sunlapse/error.h"
#include "verbs.h"

namespace sunlapse::cli {

namespace {

std::string got(const std::string& text) {
    return ", got '" + text + "'";
}

// Digits and a sign only: strtol alone would also take leading spaces.
bool whole_text(const std::string& text) {
    return !text.empty() && text.find_first_not_of("0123456789+-") == std::string::npos;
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
            if (!whole_text(text) || *end != '\0' || errno != 0 || value < least)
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
            const std::optional<double> value = parse_decimal(text);
            if (!value || *value < least || *value > most)
                return "must be a number " + range + got(text);
            return {};
        },
        "in [" + format_number(least) + ", " + format_number(most) + "]", "finite_number");
}

CLI::Validator decimal_number() {
    return CLI::Validator(
        [](std::string& text) -> std::string {
            return parse_decimal(text) ? std::string() : "must be a finite number" + got(text);
        },
        "number", "decimal_number");
}

CLI::Validator positive_number(double most) {
    const std::string range = "above 0 and at most " + format_number(most);
    return CLI::Validator(
        [most, range](std::string& text) -> std::string {
            const std::optional<double> value = parse_decimal(text);
            if (!value || !(*value > 0) || *value > most)
                return "must be a number " + range + got(text);
            return {};
        },
        "in (0, " + format_number(most) + "]", "positive_number");
}

}  // namespace sunlapse::cli
