// Writing outputs so that nothing is ever half-written.
#pragma once

#include <filesystem>
#include <functional>
#include <string>
#include <vector>

namespace sunlapse {

// A sibling temporary path for `target` ("name.tmp-<pid>-<n>.ext", keeping
// the extension so libraries that look at it still work).
std::filesystem::path temporary_sibling(const std::filesystem::path& target);

// Whether a file name is one of temporary_sibling()'s: "name.tmp-<pid>-<n>"
// and any extension after it.
bool is_temporary_sibling_name(const std::string& file_name);

// Calls write(temp) and then renames temp onto target; on any exception the
// temporary is removed and the exception propagates, leaving target as it was.
void write_atomically(const std::filesystem::path& target,
                      const std::function<void(const std::filesystem::path&)>& write);

// Writes text atomically.
void write_text_file(const std::filesystem::path& target, const std::string& text);

// Reads a whole text file; throws Error naming it when unreadable.
std::string read_text_file(const std::filesystem::path& path);

// The path's extension with its dot, in lower case: "F.EXR" -> ".exr", "F" -> "".
std::string lower_extension(const std::filesystem::path& path);

// An input that an output must not replace, and what it is ("the input
// pack", "the bake's manifest"), for the message.
struct NamedInput {
    std::filesystem::path path;
    std::string what;
};

// The longest output file name check_output_path() takes, in bytes: the
// temporaries written beside an output are up to 46 bytes longer, and a
// file system takes 255.
inline constexpr std::size_t kLongestOutputName = 200;

// Checks an output path before any work is done, so that a run that cannot
// write its result fails at once and destroys nothing: throws Error naming
// `option` when `output` is empty, is a folder, lies in an existing folder
// that cannot be written, does not end in `extension` (when one is given,
// any case: ".exr"), has a file name longer than kLongestOutputName, or is
// the same file as one of `inputs` that exists.
void check_output_path(const std::filesystem::path& output, const std::string& option,
                       const std::string& extension = {},
                       const std::vector<NamedInput>& inputs = {});

// `path` absolute, with the symbolic links of the part that exists followed
// and the rest normalised by its text. lexically_normal() alone takes
// "link/.." as "." whatever the link points to, which is not the folder the
// system opens (a spec's relative scene, read through a linked folder).
std::filesystem::path resolved_path(const std::filesystem::path& path);

// The folders a run makes for its outputs, removed again when it fails:
// remembers which of `folder` and its parents do not exist yet, and on
// destruction removes those that are still empty, unless keep() was called.
// A refused import or a render whose GL fails then leaves no empty folder.
class FoldersMadeForOutput {
  public:
    explicit FoldersMadeForOutput(const std::filesystem::path& folder);
    ~FoldersMadeForOutput();
    FoldersMadeForOutput(const FoldersMadeForOutput&) = delete;
    FoldersMadeForOutput& operator=(const FoldersMadeForOutput&) = delete;
    void keep() { missing_.clear(); }

  private:
    std::vector<std::filesystem::path> missing_;  // deepest first
};

}  // namespace sunlapse
