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

void set_exit_code(int code) {
    g_exit_code = code;
}

bool stderr_is_terminal() {
    return ::isatty(STDERR_FILENO) != 0;
}

}  // namespace sunlapse::cli

namespace {

using namespace sunlapse::cli;

// Every option that takes a value refuses an empty one: CLI11 reads "" as 0
// for a number and as no path for a file.
void refuse_empty_values(CLI::App& app) {
    const CLI::Validator not_empty(
        [](std::string& text) { return text.empty() ? std::string("the value is empty") : ""; }, "",
        "not_empty");
    for (CLI::App* verb : app.get_subcommands({}))
        for (CLI::Option* option : verb->get_options())
            if (option->get_type_size_max() > 0) option->check(not_empty);
}

std::string verb_names(const CLI::App& app) {
    std::string names;
    for (const CLI::App* verb : app.get_subcommands({}))
        names += (names.empty() ? "" : ", ") + verb->get_name();
    return names;
}

// The verb named on the command line, if any: an error's pointer to its
// --help. The verb is the first word that is not an option ("sunlapse help
// render" names no verb: 'help' is unknown).
const CLI::App* named_verb(const CLI::App& app, int argc, char** argv) {
    for (int i = 1; i < argc; ++i) {
        if (argv[i][0] == '-') continue;
        for (const CLI::App* verb : app.get_subcommands({}))
            if (verb->get_name() == argv[i]) return verb;
        return nullptr;
    }
    return nullptr;
}

}  // namespace

int main(int argc, char** argv) {
    CLI::App app{
        "sunlapse: full global illumination under a sun that moves through a whole day.\n"
        "Pipeline: plan -> bake -> import -> render/view. Run 'sunlapse VERB --help'."};
    app.require_subcommand(1);
    app.set_version_flag("--version", "sunlapse " SUNLAPSE_VERSION);
    std::sort(registry().begin(), registry().end(),
              [](const Entry& a, const Entry& b) { return a.order < b.order; });
    for (const Entry& e : registry()) e.setup(app);
    refuse_empty_values(app);
    const CLI::App* verb = named_verb(app, argc, argv);
    if (!verb && argc > 1 && argv[1][0] != '-') {
        std::cerr << "sunlapse: error: unknown verb '" << argv[1] << "' (" << verb_names(app)
                  << ")\n";
        return 2;
    }
    // Without a verb CLI11 says only "A subcommand is required", not which
    // option it did not know.
    if (!verb)
        for (int i = 1; i < argc; ++i) {
            const std::string word = argv[i];
            if (word == "-h" || word == "--help" || word == "--version") continue;
            std::cerr << "sunlapse: error: unknown option '" << word
                      << "' before any verb (sunlapse VERB [OPTIONS]; verbs: " << verb_names(app)
                      << ")\n";
            return 2;
        }
    try {
        app.parse(argc, argv);
    } catch (const CLI::Success& e) {
        return app.exit(e);  // --help, --version
    } catch (const CLI::ParseError& e) {
        // One line, as every other error: CLI11's own would add a second.
        std::cerr << "sunlapse: error: " << e.what() << " (see 'sunlapse "
                  << (verb ? verb->get_name() + " " : std::string()) << "--help')\n";
        return 2;
    } catch (const sunlapse::Error& e) {
        std::cerr << "sunlapse: error: " << e.what() << "\n";
        return 2;
    } catch (const std::exception& e) {
        std::cerr << "sunlapse: internal error: " << e.what() << "\n";
        return 3;
    }
    return g_exit_code;
}
