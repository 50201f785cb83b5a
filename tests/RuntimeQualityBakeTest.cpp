// The runtime against Cycles (issue 6, "Quality"), on a tiny bake of the demo
// hall (64x48, 16 samples, 3 bounces; keyframes at 9:00, 9:20, 9:40, 10:00):
//   (a) `render --only direct` at a keyframe minute against the bake's own
//       direct image there;
//   (b) the full composite at 9:10, a minute BETWEEN keyframes that the pack
//       never saw, against Cycles at 9:10: gi(9:10) + s(9:10) sky, which is
//       one render of sun + sky at s(t) because light is linear in the
//       emitters (tests/support/runtime_quality.h).
// Figures: PSNR of the display images (one exposure: the full frame's
// auto_exposure) and Yee's failing pixels; definitions in runtime_quality.h.
//
// At 64x48 and 16 samples the Cycles images are noisy, so every bound is set
// against the noise measured here: the same reference rendered with another
// Cycles seed. Cycles filters each pixel (Blackman-Harris, 3 px across); so
// does `sunlapse render` (its direct light supersampled, 3 x 3 samples in 4
// jittered passes, and resolved with that filter: --supersampling,
// --jitter-passes), and at 64x48, where edges are a large part of the image, the test holds it to
// the noise bound as rendered. The demo-size figures (the goal check: composite >= 30 dB and < 1 %
// failing, direct >= 32 dB) come from scripts/measure_quality.sh and are in docs/runtime.md.
#include <gtest/gtest.h>

#include <iostream>

#include "bake_fixture.h"
#include "runtime_quality.h"
#include "sunlapse/manifest.h"

namespace sunlapse {
namespace {

using test::quoted;
using test::run_cli;
using test::run_command;

void print(const char* what, const quality::Figures& f) {
    std::cout << what << ": PSNR " << f.psnr_db << " dB, failing " << f.failing_percent() << " % ("
              << f.pixels_failed << "/" << f.pixels << "), exposure " << f.exposure << "\n";
}

class RuntimeQuality : public ::testing::Test {
  protected:
    void SetUp() override {
        if (!test::have_program("blender"))
            GTEST_SKIP() << "blender is not on PATH (Debian package blender)";
        dir_ = test::scratch_dir();
    }
    // Renders the pack; skips the test when this machine has no EGL / GL 4.5.
    void render(const std::string& args, const std::filesystem::path& out) {
        const test::RunResult r =
            run_cli("render " + quoted(pack_) + " " + args + " -o " + quoted(out));
        if (r.exit_code != 0 && test::says_no_gl(r.output)) SUNLAPSE_NO_GL(r.output);
        ASSERT_EQ(r.exit_code, 0) << r.output;
    }
    std::filesystem::path dir_, pack_;
};

TEST_F(RuntimeQuality, DirectAndCompositeBetweenKeyframesMatchCycles) {
    test::TinySpec keys;  // 64x48, 16 samples, 3 bounces
    keys.first_minute = 540, keys.last_minute = 600, keys.step_minutes = 20;
    test::TinySpec ref = keys;
    ref.first_minute = ref.last_minute = 550;  // between keyframes 540 and 560
    const auto keys_spec = test::write_tiny_spec(dir_, keys, "keys.json");
    const auto ref_spec = test::write_tiny_spec(dir_, ref, "ref.json");
    const auto k = dir_ / "keys", r0 = dir_ / "ref", r1 = dir_ / "ref_seed1";

    for (const auto& [spec, out] : {std::pair{keys_spec, k}, std::pair{ref_spec, r0}}) {
        const test::RunResult bake =
            run_cli("bake " + quoted(spec) + " -o " + quoted(out) + " --threads 2");
        ASSERT_EQ(bake.exit_code, 0) << bake.output;
    }
    // The same reference frame and sky with Cycles seed 1: independent noise.
    const test::RunResult seed1 =
        run_command("blender -b --factory-startup -noaudio -P " +
                    quoted(test::source_root() / "bake_scripts" / "blender_render.py") +
                    " -- --manifest " + quoted(r0 / "manifest.json") + " --out " + quoted(r1) +
                    " --frames 0 --sky --seed 1 --threads 2");
    ASSERT_EQ(seed1.exit_code, 0) << seed1.output;
    pack_ = dir_ / "keys.pack.exr";
    const test::RunResult imported =
        run_cli("import " + quoted(k) + " -o " + quoted(pack_) + " --keyframes all");
    ASSERT_EQ(imported.exit_code, 0) << imported.output;

    render("--minute 560 --only direct", dir_ / "direct_560.exr");
    render("--minute 560 --only direct --supersampling 1 --jitter-passes 1",
           dir_ / "direct_560_ss1.exr");
    render("--minute 550", dir_ / "composite_550.exr");

    const Manifest km = read_manifest(k / "manifest.json");
    const Manifest rm = read_manifest(r0 / "manifest.json");
    ASSERT_EQ(km.frames.at(1).minute, 560);
    ASSERT_EQ(rm.frames.at(0).minute, 550);
    const Image key_full =
        quality::sun_and_sky(quality::read_rgb(k / "gi" / "0001.exr"),
                             quality::read_rgb(k / "sky.exr"), km.frames[1].sky_scale);
    const double s550 = rm.frames[0].sky_scale;
    const Image cycles0 = quality::sun_and_sky(quality::read_rgb(r0 / "gi" / "0000.exr"),
                                               quality::read_rgb(r0 / "sky.exr"), s550);
    const Image cycles1 = quality::sun_and_sky(quality::read_rgb(r1 / "gi" / "0000.exr"),
                                               quality::read_rgb(r1 / "sky.exr"), s550);
    const float key_exposure = auto_exposure(key_full);
    const float exposure = auto_exposure(cycles0);

    // (a) direct only, at keyframe 9:20.
    const Image cycles_direct = quality::read_rgb(k / "direct" / "0001.exr");
    const auto direct =
        quality::compare(quality::read_rgb(dir_ / "direct_560.exr"), cycles_direct, key_exposure);
    const auto direct_ss1 = quality::compare(quality::read_rgb(dir_ / "direct_560_ss1.exr"),
                                             cycles_direct, key_exposure);
    // Noise of Cycles' direct image alone (9:10; seed 1 against seed 0).
    const auto direct_noise =
        quality::compare(quality::read_rgb(r1 / "direct" / "0000.exr"),
                         quality::read_rgb(r0 / "direct" / "0000.exr"), exposure);
    print("direct (as rendered: supersampled, Cycles' pixel filter)", direct);
    print("direct (one sample per pixel)", direct_ss1);
    print("direct: Cycles seed 1 vs seed 0", direct_noise);
    // Two independent renders differ by twice the noise variance, a noise-free
    // exact image from one render by once: so the exact image would score
    // 3 dB ABOVE direct_noise. The runtime must at least reach direct_noise:
    // 3 dB of room for its own error (shadow edges, shading), which is as
    // large as the reference's noise. A missing 1/pi (-10 dB), a shadow
    // offset by a pixel or a wrong camera fall far below. (Measured when
    // written: 24.5 dB, 5.1 % against the noise's 23.0 dB, 4.6 %.)
    EXPECT_GE(direct.psnr_db, direct_noise.psnr_db);
    // Yee's metric sees the noise too; the runtime's failing pixels may
    // exceed the noise's by 2 % of the image (61 pixels: the hall's sunlit
    // patch outlines are ~300 pixels long at this size).
    EXPECT_LE(direct.failing_percent(), direct_noise.failing_percent() + 2.0);
    // One sample per pixel, every sunlit edge is a step: the anti-aliasing
    // must be what brings it up (measured 17.5 dB before the renderer had it;
    // 25.1 dB against 18.2 dB at one sample on 2026-12-14). 3 dB: it must at
    // least halve the error's energy, where it measured 6.9 dB.
    EXPECT_GT(direct.psnr_db, direct_ss1.psnr_db + 3.0);

    // (b) composite at 9:10 against Cycles at 9:10.
    const auto composite =
        quality::compare(quality::read_rgb(dir_ / "composite_550.exr"), cycles1, exposure);
    const auto composite_noise = quality::compare(cycles1, cycles0, exposure);
    print("composite 9:10 vs Cycles seed 1", composite);
    print("composite: Cycles seed 1 vs seed 0", composite_noise);
    // Against the seed-1 reference, whose noise is independent of the bake's
    // (seed 0) that the pack came from. The pack carries some of the bake's
    // noise (four keyframes, K = 4: PCA cannot separate it), so the runtime
    // is itself a noisy render, and the right bound is the distance between
    // two renders: the runtime must be no further from Cycles than Cycles is
    // from itself with another seed (measured when written: 18.6 dB, 42.3 %
    // against 17.9 dB, 43.6 %; before the renderer's anti-aliasing it was
    // allowed 2 dB below, and measured 16.9 dB).
    EXPECT_GE(composite.psnr_db, composite_noise.psnr_db);
    // 2 % of 3072 = 61 pixels, as for the direct light above: the sunlit
    // outlines where the two renderers' filters differ (measured 39.2 %
    // against the noise's 42.1 % on 2026-12-14: below it, not only within).
    EXPECT_LE(composite.failing_percent(), composite_noise.failing_percent() + 2.0);
}

}  // namespace
}  // namespace sunlapse
