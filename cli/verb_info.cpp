// sunlapse info PACK [--json]: what a pack holds (size, mode, image size, K,
// keyframe minutes, variance captured, format version).
#include <filesystem>
#include <iostream>
#include <memory>
#include <nlohmann/json.hpp>
#include <string>

#include "sunlapse/clock.h"
#include "sunlapse/pack.h"
#include "verbs.h"

namespace sunlapse::cli {
namespace {

namespace fs = std::filesystem;

struct InfoVerbOptions {
    std::string pack;
    bool json = false;
};

double variance_captured(const Pack& pack) {
    double all = 0, kept = 0;
    for (std::size_t i = 0; i < pack.variance.size(); ++i) {
        all += pack.variance[i];
        if (int(i) < pack.components()) kept += pack.variance[i];
    }
    return all > 0 ? kept / all : 1.0;
}

void run(const InfoVerbOptions& o) {
    const Pack pack = read_pack(o.pack);
    const auto bytes = fs::file_size(o.pack);
    if (o.json) {
        nlohmann::json j;
        j["file"] = o.pack;
        j["bytes"] = bytes;
        j["format_version"] = pack.format_version;
        j["mode"] = pack.mode;
        j["width"] = pack.width;
        j["height"] = pack.height;
        j["components"] = pack.components();
        j["keyframes"] = pack.keyframes();
        j["keyframe_minutes"] = pack.keyframe_minutes;
        j["variance_captured"] = variance_captured(pack);
        j["has_mean"] = pack.mean.has_value();
        j["camera"] = pack.camera;
        j["scene"] = pack.scene;
        j["scene_hash"] = pack.scene_hash;
        j["sun_samples"] = pack.sun.size();
        // The minutes the pack can light: outside them it has no sun.
        if (!pack.sun.empty()) {
            j["first_minute"] = pack.sun.front().minute;
            j["last_minute"] = pack.sun.back().minute;
        }
        if (pack.probes) {
            j["probes"] = {{"count", pack.probes->count()},
                           {"counts", pack.probes->counts},
                           {"components", pack.probes->components()}};
        }
        // A file name or scene path need not be UTF-8 (Linux names are
        // bytes); JSON text must be, so such bytes print as U+FFFD.
        std::cout << j.dump(2, ' ', false, nlohmann::json::error_handler_t::replace) << "\n";
        return;
    }
    std::cout << o.pack << "\n"
              << "  size             " << bytes << " bytes\n"
              << "  format version   " << pack.format_version << "\n"
              << "  mode             " << pack.mode << "\n"
              << "  image size       " << pack.width << "x" << pack.height << "\n"
              << "  components (K)   " << pack.components() << (pack.mean ? " + mean" : "") << "\n"
              << "  variance         " << variance_captured(pack) * 100.0 << " % captured\n"
              << "  keyframes (T)    " << pack.keyframes() << "\n"
              << "  keyframe minutes";
    for (int m : pack.keyframe_minutes) std::cout << " " << m << " (" << clock_text(m) << ")";
    std::cout << "\n"
              << "  sun table        " << pack.sun.size() << " frames";
    if (!pack.sun.empty())
        std::cout << ", " << clock_text(pack.sun.front().minute) << " to "
                  << clock_text(pack.sun.back().minute);
    std::cout << "\n"
              << "  probes           ";
    if (pack.probes)
        std::cout << pack.probes->count() << " (" << pack.probes->counts[0] << " x "
                  << pack.probes->counts[1] << " x " << pack.probes->counts[2] << "), "
                  << pack.probes->components() << " components";
    else
        std::cout << "none (added objects take the screen-space light)";
    std::cout << "\n"
              << "  camera           " << pack.camera << "\n"
              << "  scene            " << pack.scene << " (" << pack.scene_hash << ")\n";
}

const Registration registration(40, [](CLI::App& app) {
    auto o = std::make_shared<InfoVerbOptions>();
    CLI::App* verb =
        app.add_subcommand("info", "What a pack holds: size, mode, K, keyframes, variance");
    verb->add_option("pack", o->pack, "Pack file (.exr)")->required();
    verb->add_flag("--json", o->json, "Print JSON (keys include components and keyframe_minutes)");
    verb->callback([o] { run(*o); });
});

}  // namespace
}  // namespace sunlapse::cli
