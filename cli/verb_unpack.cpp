// sunlapse unpack PACK --minute M -o OUT.exr: the pack's indirect light at any
// minute, reconstructed on the CPU (sunlapse/reconstruct.h), as a float EXR.
#include <iostream>
#include <memory>
#include <string>

#include "sunlapse/files.h"
#include "sunlapse/reconstruct.h"
#include "sunlapse/render_options.h"
#include "sunlapse/weights.h"
#include "verbs.h"

namespace sunlapse::cli {
namespace {

struct UnpackVerbOptions {
    std::string pack;
    double minute = 0;
    std::string out;
};

void run(const UnpackVerbOptions& o) {
    check_output_path(o.out, "-o", ".exr", {{o.pack, "the input pack"}});
    const Pack pack = read_pack(o.pack);
    if (const std::string outside = minutes_outside_warning(pack, {o.minute}); !outside.empty())
        std::cerr << "sunlapse: warning: " << outside << "\n";
    write_exr(o.out, indirect_at(pack, o.minute), ExrPixelType::Float);
    std::cout << "wrote " << o.out << ": indirect light at minute " << o.minute << "\n";
}

const Registration registration(45, [](CLI::App& app) {
    auto o = std::make_shared<UnpackVerbOptions>();
    CLI::App* verb =
        app.add_subcommand("unpack", "The pack's indirect light at a minute, as an EXR");
    verb->add_option("pack", o->pack, "Pack file (.exr)")->required();
    verb->add_option("--minute", o->minute,
                     "Local clock minutes since midnight, 0 to 1439 (fractions allowed)")
        ->check(finite_number(0, kMinutesPerDay - 1))
        ->required();
    verb->add_option("-o,--out", o->out, "EXR file to write")->required();
    verb->callback([o] { run(*o); });
});

}  // namespace
}  // namespace sunlapse::cli
