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

}  // namespace

CLI::Validator whole_number(long least, long most) {
    const std::string range = most == kNoLimit
                                  ? ">= " + std::to_string(least)
                                  : "from " + std::to_string(least) + " to " + std::to_string(most);
    return CLI::Validator(
        [least, most, range](std::string& text) -> std::string {
            char* end = nullptr;
            errno = 0;
            const long value = std::strtol(text.c_str(), &end, 10);
            if (text.empty() || *end != '\0' || errno != 0 || value < least || value > most)
                return "must be a whole number " + range + got(text);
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
            char* end = nullptr;
            const double value = std::strtod(text.c_str(), &end);
            if (text.empty() || *end != '\0' || !std::isfinite(value) || value < least ||
                value > most)
                return "must be a number " + range + got(text);
            return {};
        },
        "in [" + format_number(least) + ", " + format_number(most) + "]", "finite_number");
}

}  // namespace sunlapse::cli
