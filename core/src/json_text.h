// Parsing the JSON that people write (specs) and that bakes keep
// (manifests): a file that is not JSON is one line naming the file, and the
// line and column where it stops being JSON, without nlohmann's exception
// names.
#pragma once

#include <nlohmann/json.hpp>
#include <string>

namespace sunlapse {

// Throws Error "WHERE: line L, column C: not valid JSON: REASON", also for a
// number too large for a double ("number overflow parsing '1e400'"), and
// "WHERE: key \"mode\" is given twice in one object".
nlohmann::json parse_json_text(const std::string& text, const std::string& where);

}  // namespace sunlapse
