#include "sunlapse/files.h"

#include <unistd.h>

#include <atomic>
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

void write_atomically(const fs::path& target, const std::function<void(const fs::path&)>& write) {
    if (target.has_parent_path()) {
        std::error_code ec;
        fs::create_directories(target.parent_path(), ec);
        if (ec) throw Error(target.parent_path().string() + ": cannot create folder: " + ec.message());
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
        std::ofstream out(temp, std::ios::binary);
        out << text;
        out.close();
        if (!out) throw Error(target.string() + ": cannot write");
    });
}

std::string read_text_file(const fs::path& path) {
    std::ifstream in(path, std::ios::binary);
    if (!in) throw Error(path.string() + ": cannot open for reading");
    std::ostringstream text;
    text << in.rdbuf();
    if (in.bad()) throw Error(path.string() + ": read error");
    return text.str();
}

}  // namespace sunlapse
