// End to end on a tiny real Blender bake of the demo hall: import it, then
// judge every source frame's reconstruction FROM THE PACK FILE, independently
// of the importer's own verification.
#include <gtest/gtest.h>

#include <nlohmann/json.hpp>

#include "bake_fixture.h"
#include "sunlapse/composite_judge.h"
#include "sunlapse/import.h"
#include "sunlapse/import_denoise.h"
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

    const Bake baked_frames = read_bake(bake);
    std::vector<bool> usable;
    std::vector<int> usable_frames;
    for (std::size_t t = 0; t < baked_frames.manifest.frames.size(); ++t) {
        usable.push_back(baked_frames.rendered[t] && baked_frames.manifest.frames[t].sun_up());
        if (usable.back()) usable_frames.push_back(int(t));
    }
    ASSERT_GE(usable_frames.size(), 2u) << "the tiny day needs sunlit frames";
    // A Blender bake has each frame's noise image: the importer judges beyond
    // each frame's noise band, and so does this check.
    for (const int t : usable_frames)
        ASSERT_FALSE(baked_frames.noise[t].pixels.empty()) << "frame " << t;

    // Twice: with the default denoising (docs/import.md "Denoising"), where
    // the importer's reference is each frame denoised, and with --denoise off,
    // where it is the frame as baked.
    for (const bool denoised : {true, false}) {
        SCOPED_TRACE(denoised ? "denoised (default)" : "--denoise off");
        const std::string name = denoised ? "default" : "off";
        const fs::path pack_path = dir / ("hall." + name + ".pack.exr");
        const fs::path report_dir = dir / ("report." + name);
        const RunResult imported =
            run_cli("import " + quoted(bake) + " -o " + quoted(pack_path) + " --report " +
                    quoted(report_dir) + (denoised ? "" : " --denoise off"));
        ASSERT_EQ(imported.exit_code, 0) << imported.output;
        const auto report = nlohmann::json::parse(read_text(report_dir / "report.json"));
        EXPECT_TRUE(report["all_frames_pass"].get<bool>());
        ASSERT_TRUE(report["noise"]["per_frame_noise_band"].get<bool>());
        // Fewer than kMinFramesForNoise frames: no spectral noise floor.
        ASSERT_FALSE(report["noise"]["applied"].get<bool>());

        // Independent check: the pack file as written, reconstructed at each
        // frame's minute as the runtime does, against the reference judged the
        // same way. The denoised reference is rebuilt here from the bake as
        // read, through the library's public denoising stage, not taken from
        // the importer's run.
        Bake frames = baked_frames;
        const DenoiseDecision decision =
            decide_denoise(frames, usable_frames, denoised ? DenoiseMode::Auto : DenoiseMode::Off,
                           ReferenceMode::Denoised);
        ASSERT_EQ(decision.apply, denoised) << decision.reason;
        if (denoised) denoise_bake_frames(frames, usable_frames, decision.options, {});

        const Pack pack = read_pack(pack_path);
        JudgeOptions options;
        options.metric.fov_degrees = default_fov_degrees(pack.width);
        // The import's default allowance, 0.02 % of 64 x 48 = 0.61 pixels, is
        // no pixel at all (docs/import.md): pinned here, not read from the
        // report under test, so a wrongly grown allowance cannot pass itself.
        ASSERT_EQ(report["max_failing_pixels"].get<long>(), 0);
        options.max_failing_pixels = 0;
        const CompositeJudge judge(frames, frames.indirect, usable, options, &frames.noise);
        for (const int t : usable_frames) {
            const int minute = frames.manifest.frames[t].minute;
            const PdiffResult r = judge.judge(t, indirect_at(pack, minute));
            EXPECT_TRUE(judge.passes(r)) << "frame " << t << " (minute " << minute
                                         << "): " << r.pixels_failed << " pixels fail";
        }
    }
}

}  // namespace
}  // namespace sunlapse
