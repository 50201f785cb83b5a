// Parsing the JSON that people write (specs) and that bakes keep
// (manifests): a file that is not JSON is one line naming the file, and the
// line and column where it stops being JSON, without nlohmann's exception
// names.
#pragma once

#include <nlohmann/json.hpp>
#include <optional>
#include <string>

namespace sunlapse {

// Throws Error "WHERE: line L, column C: not valid JSON: REASON", also for a
// number too large for a double ("number overflow parsing '1e400'"), and
// "WHERE: key \"mode\" is given twice in one object".
nlohmann::json parse_json_text(const std::string& text, const std::string& where);

// The integer a JSON number holds when it is one within [-1e9, 1e9] (what
// the readers take as an int), else nullopt. Unsigned numbers are compared
// as unsigned: 18446744073709551615 read as a long long is -1.
std::optional<int> json_int(const nlohmann::json& v);

}  // namespace sunlapse
