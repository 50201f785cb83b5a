#include "json_text.h"

#include <algorithm>
#include <set>
#include <string>
#include <vector>

#include "sunlapse/error.h"

namespace sunlapse {

namespace {

using nlohmann::json;

// nlohmann's message without its "[json.exception.parse_error.101] parse
// error at line 1, column 2: " or "[json.exception.out_of_range.406] ".
std::string reason_of(const json::exception& e) {
    std::string reason = e.what();
    const auto bracket = reason.find("] ");
    if (bracket != std::string::npos) reason = reason.substr(bracket + 2);
    const auto colon = reason.find(": ");
    if (dynamic_cast<const json::parse_error*>(&e) && colon != std::string::npos)
        reason = reason.substr(colon + 2);
    return reason;
}

// Line and column of text[end], counted from 1.
[[noreturn]] void fail_at(const std::string& where, const std::string& text, std::size_t end,
                          const std::string& reason) {
    end = std::min(end, text.size());
    int line = 1, column = 1;
    for (std::size_t i = 0; i < end; ++i) {
        if (text[i] == '\n') {
            ++line;
            column = 1;
        } else {
            ++column;
        }
    }
    throw Error(where + ": line " + std::to_string(line) + ", column " + std::to_string(column) +
                ": not valid JSON: " + reason);
}

}  // namespace

json parse_json_text(const std::string& text, const std::string& where) {
    // JSON allows a key twice in one object and nlohmann keeps the last; in a
    // file a person edits that is a mistake that silently wins, so say so.
    std::vector<std::set<std::string>> keys;
    const json::parser_callback_t refuse_repeated_keys = [&](int, json::parse_event_t event,
                                                             json& parsed) {
        if (event == json::parse_event_t::object_start) keys.emplace_back();
        if (event == json::parse_event_t::object_end) keys.pop_back();
        if (event == json::parse_event_t::key &&
            !keys.back().insert(parsed.get<std::string>()).second)
            throw Error(where + ": key " + parsed.dump() + " is given twice in one object");
        return true;
    };
    try {
        return json::parse(text, refuse_repeated_keys);
    } catch (const json::parse_error& e) {
        // e.byte is the 1-based index of the last character read.
        fail_at(where, text, e.byte == 0 ? 0 : e.byte - 1, reason_of(e));
    } catch (const json::out_of_range& e) {
        // No position: the number is named in quotes; find it in the text.
        const std::string reason = reason_of(e);
        const auto open = reason.find('\'');
        const auto close = reason.rfind('\'');
        std::size_t at = 0;
        if (open != std::string::npos && close > open)
            at = text.find(reason.substr(open + 1, close - open - 1));
        fail_at(where, text, at == std::string::npos ? 0 : at, reason);
    }
}

std::optional<int> json_int(const nlohmann::json& v) {
    constexpr long long kLimit = 1000000000LL;
    if (!v.is_number_integer()) return std::nullopt;
    if (v.is_number_unsigned())
        return v.get<unsigned long long>() <= static_cast<unsigned long long>(kLimit)
                   ? std::optional<int>(int(v.get<unsigned long long>()))
                   : std::nullopt;
    const long long i = v.get<long long>();
    return i >= -kLimit && i <= kLimit ? std::optional<int>(int(i)) : std::nullopt;
}

}  // namespace sunlapse
