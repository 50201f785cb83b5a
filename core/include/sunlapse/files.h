// Writing outputs so that nothing is ever half-written.
#pragma once

#include <filesystem>
#include <functional>
#include <string>

namespace sunlapse {

// A sibling temporary path for `target` ("name.tmp-<pid>-<n>.ext", keeping
// the extension so libraries that look at it still work).
std::filesystem::path temporary_sibling(const std::filesystem::path& target);

// Calls write(temp) and then renames temp onto target; on any exception the
// temporary is removed and the exception propagates, leaving target as it was.
void write_atomically(const std::filesystem::path& target,
                      const std::function<void(const std::filesystem::path&)>& write);

// Writes text atomically.
void write_text_file(const std::filesystem::path& target, const std::string& text);

// Reads a whole text file; throws Error naming it when unreadable.
std::string read_text_file(const std::filesystem::path& path);

}  // namespace sunlapse
