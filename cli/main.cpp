#include <unistd.h>

#include <algorithm>
#include <iostream>
#include <vector>

#include "sunlapse/error.h"
#include "verbs.h"

namespace sunlapse::cli {
namespace {

struct Entry {
    int order;
    VerbSetup setup;
};

std::vector<Entry>& registry() {
    static std::vector<Entry> entries;
    return entries;
}

int g_exit_code = 0;

}  // namespace

Registration::Registration(int order, VerbSetup setup) {
    registry().push_back({order, std::move(setup)});
}

void set_exit_code(int code) { g_exit_code = code; }

bool stderr_is_terminal() { return ::isatty(STDERR_FILENO) != 0; }

}  // namespace sunlapse::cli

int main(int argc, char** argv) {
    using namespace sunlapse::cli;
    CLI::App app{
        "sunlapse: full global illumination under a sun that moves through a whole day.\n"
        "Pipeline: plan -> bake -> import -> render/view. Run 'sunlapse VERB --help'."};
    app.require_subcommand(1);
    std::sort(registry().begin(), registry().end(),
              [](const Entry& a, const Entry& b) { return a.order < b.order; });
    for (const Entry& e : registry()) e.setup(app);
    try {
        app.parse(argc, argv);
    } catch (const CLI::ParseError& e) {
        // CLI11 prints help (exit 0) and usage errors (non-zero) itself.
        const int code = app.exit(e);
        return code == 0 ? 0 : 2;
    } catch (const sunlapse::Error& e) {
        std::cerr << "sunlapse: error: " << e.what() << "\n";
        return 2;
    } catch (const std::exception& e) {
        std::cerr << "sunlapse: internal error: " << e.what() << "\n";
        return 3;
    }
    return g_exit_code;
}
