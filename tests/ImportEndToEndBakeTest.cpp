// End to end on a tiny real Blender bake of the demo hall: import it, then
// judge every source frame's reconstruction FROM THE PACK FILE, independently
// of the importer's own verification.
#include <gtest/gtest.h>

#include <nlohmann/json.hpp>

#include "bake_fixture.h"
#include "sunlapse/composite_judge.h"
#include "sunlapse/import.h"
#include "sunlapse/pack.h"
#include "sunlapse/reconstruct.h"

namespace sunlapse {
namespace {

namespace fs = std::filesystem;
using namespace sunlapse::test;

TEST(ImportEndToEnd, EveryFrameOfARealBakeIsInvisibleFromThePack) {
    if (!have_program("blender")) GTEST_SKIP() << "blender is not on PATH (Debian package blender)";
    const fs::path dir = scratch_dir();
    TinySpec spec;  // 64x48, 16 samples, 4 frames from 05:00 to 18:00
    const fs::path bake = dir / "bake";
    const RunResult baked =
        run_cli("bake " + quoted(write_tiny_spec(dir, spec)) + " -o " + quoted(bake) + " --jobs 2");
    ASSERT_EQ(baked.exit_code, 0) << baked.output;

    const fs::path pack_path = dir / "hall.pack.exr";
    const RunResult imported = run_cli("import " + quoted(bake) + " -o " + quoted(pack_path) +
                                       " --report " + quoted(dir / "report"));
    ASSERT_EQ(imported.exit_code, 0) << imported.output;
    const auto report = nlohmann::json::parse(read_text(dir / "report" / "report.json"));
    EXPECT_TRUE(report["all_frames_pass"].get<bool>());

    // Independent check: the file as written, the bake as read, the same judge.
    const Pack pack = read_pack(pack_path);
    const Bake frames = read_bake(bake);
    std::vector<bool> usable;
    for (std::size_t t = 0; t < frames.manifest.frames.size(); ++t)
        usable.push_back(frames.rendered[t] && frames.manifest.frames[t].sun_up());
    ASSERT_GE(std::count(usable.begin(), usable.end(), true), 2)
        << "the tiny day needs sunlit frames";
    // Fewer than kMinFramesForNoise frames: the reference is the bake itself.
    ASSERT_FALSE(report["noise"]["applied"].get<bool>());
    JudgeOptions options;
    options.metric.fov_degrees = default_fov_degrees(pack.width);
    options.max_failing_pixels = report["max_failing_pixels"].get<long>();
    // A Blender bake has each frame's noise image: the importer judged beyond
    // each frame's noise band, and so does this check.
    ASSERT_TRUE(report["noise"]["per_frame_noise_band"].get<bool>());
    for (std::size_t t = 0; t < usable.size(); ++t)
        if (usable[t]) ASSERT_FALSE(frames.noise[t].pixels.empty()) << "frame " << t;
    const CompositeJudge judge(frames, frames.indirect, usable, options, &frames.noise);
    for (std::size_t t = 0; t < usable.size(); ++t) {
        if (!usable[t]) continue;
        const int minute = frames.manifest.frames[t].minute;
        const PdiffResult r = judge.judge(int(t), indirect_at(pack, minute));
        EXPECT_TRUE(judge.passes(r))
            << "frame " << t << " (minute " << minute << "): " << r.pixels_failed << " pixels fail";
    }
}

}  // namespace
}  // namespace sunlapse
