// The one exception type that sunlapse's libraries throw for bad input: bad
// files, bad specs, bad packs. The CLI turns it into one line and a non-zero
// exit. Broken preconditions (bugs) are asserts, not Errors.
#pragma once

#include <stdexcept>
#include <string>

namespace sunlapse {

class Error : public std::runtime_error {
public:
    using std::runtime_error::runtime_error;
};

}  // namespace sunlapse
