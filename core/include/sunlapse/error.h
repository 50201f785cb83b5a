// The one exception type that sunlapse's libraries throw for bad input: bad
// files, bad specs, bad packs. The CLI turns it into one line and a non-zero
// exit. Broken preconditions (bugs) are asserts, not Errors.
#pragma once

#include <cstdio>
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

}  // namespace sunlapse
