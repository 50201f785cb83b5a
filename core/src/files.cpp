#include "sunlapse/files.h"

#include <unistd.h>

#include <atomic>
#include <cctype>
#include <cerrno>
#include <cstring>
#include <fstream>
#include <sstream>

#include "sunlapse/error.h"

namespace sunlapse {

namespace fs = std::filesystem;

fs::path temporary_sibling(const fs::path& target) {
    static std::atomic<unsigned> counter{0};
    fs::path temp = target;
    temp.replace_filename(target.stem().string() + ".tmp-" + std::to_string(::getpid()) + "-" +
                          std::to_string(counter++) + target.extension().string());
    return temp;
}

bool is_temporary_sibling_name(const std::string& file_name) {
    const auto digits = [&](std::size_t& at) {
        const std::size_t from = at;
        while (at < file_name.size() && std::isdigit(static_cast<unsigned char>(file_name[at])))
            ++at;
        return at > from;
    };
    for (std::size_t mark = file_name.find(".tmp-"); mark != std::string::npos;
         mark = file_name.find(".tmp-", mark + 1)) {
        std::size_t at = mark + 5;
        if (!digits(at) || at >= file_name.size() || file_name[at] != '-') continue;
        ++at;
        if (digits(at) && (at == file_name.size() || file_name[at] == '.')) return true;
    }
    return false;
}

void write_atomically(const fs::path& target, const std::function<void(const fs::path&)>& write) {
    if (target.has_parent_path()) {
        std::error_code ec;
        fs::create_directories(target.parent_path(), ec);
        if (ec)
            throw Error(target.parent_path().string() + ": cannot create folder: " + ec.message());
    }
    const fs::path temp = temporary_sibling(target);
    try {
        write(temp);
        std::error_code ec;
        fs::rename(temp, target, ec);
        if (ec) throw Error(target.string() + ": cannot rename into place: " + ec.message());
    } catch (...) {
        std::error_code ignored;
        fs::remove(temp, ignored);
        throw;
    }
}

void write_text_file(const fs::path& target, const std::string& text) {
    write_atomically(target, [&](const fs::path& temp) {
        errno = 0;
        std::ofstream out(temp, std::ios::binary);
        if (!out)
            throw Error(target.string() + ": cannot write" +
                        (errno != 0 ? std::string(": ") + std::strerror(errno) : ""));
        out << text;
        out.close();
        if (!out) throw Error(target.string() + ": cannot write: the write failed");
    });
}

std::string read_text_file(const fs::path& path) {
    std::error_code ec;
    if (fs::is_directory(path, ec)) throw Error(path.string() + ": is a folder, not a file");
    std::ifstream in(path, std::ios::binary);
    if (!in) throw Error(path.string() + ": cannot open for reading");
    std::ostringstream text;
    text << in.rdbuf();
    if (in.bad()) throw Error(path.string() + ": read error");
    return text.str();
}

std::string lower_extension(const fs::path& path) {
    std::string ext = path.extension().string();
    for (char& c : ext) c = char(std::tolower(static_cast<unsigned char>(c)));
    return ext;
}

void check_output_path(const fs::path& output, const std::string& option,
                       const std::string& extension, const std::vector<NamedInput>& inputs) {
    const std::string named = option + " " + output.string();
    if (output.empty()) throw Error(option + ": the output path is empty");
    std::error_code ec;
    if (fs::is_directory(output, ec)) throw Error(named + ": is a folder, not a file");
    if (!extension.empty() && lower_extension(output) != extension)
        throw Error(named + ": must be a " + extension + " file");
    // Written through temporaries beside it (temporary_sibling(), nested
    // once for a staged pack), each up to 23 bytes longer, where a file
    // system takes 255: a longer name failed only when it was written.
    if (output.filename().string().size() > kLongestOutputName)
        throw Error(named + ": the file name is " +
                    std::to_string(output.filename().string().size()) + " bytes; at most " +
                    std::to_string(kLongestOutputName) +
                    " (its temporaries, written beside it, are longer)");
    for (const NamedInput& input : inputs) {
        if (fs::exists(output, ec) && fs::exists(input.path, ec) &&
            fs::equivalent(output, input.path, ec))
            throw Error(named + ": is " + input.what + "; write the output elsewhere");
    }
    // The nearest folder that exists must take a new file (or folders).
    fs::path folder = fs::absolute(output, ec).parent_path();
    while (!folder.empty() && !fs::exists(folder, ec) && folder != folder.parent_path())
        folder = folder.parent_path();
    if (!fs::is_directory(folder, ec))
        throw Error(named + ": " + folder.string() + " is not a folder");
    if (::access(folder.c_str(), W_OK | X_OK) != 0)
        throw Error(named + ": cannot write into " + folder.string() + ": " + std::strerror(errno));
}

fs::path resolved_path(const fs::path& path) {
    std::error_code ec;
    const fs::path absolute = fs::absolute(path, ec);
    if (ec) return path.lexically_normal();
    fs::path resolved = fs::weakly_canonical(absolute, ec);
    return ec ? absolute.lexically_normal() : resolved;
}

FoldersMadeForOutput::FoldersMadeForOutput(const fs::path& folder) {
    if (folder.empty()) return;
    std::error_code ec;
    for (fs::path at = fs::absolute(folder, ec); !ec && !at.empty() && !fs::exists(at, ec);
         at = at.parent_path()) {
        missing_.push_back(at);
        if (at == at.parent_path()) break;
    }
}

FoldersMadeForOutput::~FoldersMadeForOutput() {
    std::error_code ignored;
    for (const fs::path& folder : missing_) fs::remove(folder, ignored);  // only when empty
}

}  // namespace sunlapse
