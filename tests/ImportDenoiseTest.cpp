// `sunlapse import --denoise`: the importer denoises every usable frame from
// its noise image before anything else (import.h, docs/import.md
// "Denoising"), so a noisy but low-rank day compresses into fewer
// components x keyframes; and it says clearly when it cannot.
#include <gtest/gtest.h>

#include <fstream>
#include <iterator>
#include <limits>
#include <string>

#include "sunlapse/bake_reader.h"
#include "sunlapse/image.h"
#include "sunlapse/import.h"
#include "sunlapse/import_denoise.h"
#include "sunlapse/manifest.h"
#include "synthetic_bake.h"
#include "test_support.h"

namespace sunlapse {
namespace {

namespace fs = std::filesystem;

// The rank-2 day of ClosedLoopTest (40 frames, 48x36) with each frame's noise
// image, at sigma 0.03 on light of ~0.3: there the noise band alone measured
// K 12 with 27 keyframes (docs/import.md), far from the day's own K 2 / 9.
test::SyntheticDay noisy_day(bool write_noise) {
    return test::rank2_noisy_day(/*frames=*/40, /*step_minutes=*/15, /*swing_per_frame=*/0.2f,
                                 /*sigma=*/0.03f, /*seed=*/11, write_noise);
}

// scratch_dir() is fresh at every call, so each test takes it once.
fs::path bake_in(const fs::path& scratch, const std::string& name, bool write_noise) {
    const fs::path dir = scratch / name;
    test::write_synthetic_bake(dir, noisy_day(write_noise));
    return dir;
}

ImportResult import_with(const fs::path& dir, DenoiseMode mode) {
    ImportOptions options;
    options.denoise = mode;
    return import_bake(dir, options);
}

TEST(ImportDenoise, TheDenoisedDayNeedsFewerComponentsTimesKeyframes) {
    const fs::path dir = bake_in(test::scratch_dir(), "noisy", true);
    const ImportResult off = import_with(dir, DenoiseMode::Off);
    const ImportResult on = import_with(dir, DenoiseMode::Auto);  // every frame has noise: on
    EXPECT_FALSE(off.report.denoised);
    EXPECT_TRUE(on.report.denoised);
    EXPECT_TRUE(off.report.all_pass);
    EXPECT_TRUE(on.report.all_pass);
    const int off_size = off.pack.components() * off.pack.keyframes();
    const int on_size = on.pack.components() * on.pack.keyframes();
    std::printf("denoise off: K %d x %d keyframes; on: K %d x %d keyframes\n",
                off.pack.components(), off.pack.keyframes(), on.pack.components(),
                on.pack.keyframes());
    // Measured off K 12-13 x 27 = 324-351 (13 with the PCA's changes in
    // the tree at 17:30), on K 3 x 21 = 63. Half is a margin
    // over seeds while still far from equal: the noise band alone lets the
    // Gaussian tail of 0.03 noise fail single pixels until K is large.
    EXPECT_LT(2 * on_size, off_size);
    bool noted = false;
    for (const std::string& n : on.report.notes) noted = noted || n.rfind("denoise: every", 0) == 0;
    EXPECT_TRUE(noted) << "a note line says the frames were denoised";
    // The reference line named "the frames as baked" right after the line
    // that said every frame was denoised.
    EXPECT_EQ(on.report.noise.reason.rfind("the denoised frames; ", 0), 0u)
        << on.report.noise.reason;
    EXPECT_EQ(off.report.noise.reason.rfind("the frames as baked; ", 0), 0u)
        << off.report.noise.reason;
    ASSERT_EQ(on.report.frames.size(), 40u);  // noisy_day's, each checked below
    ASSERT_EQ(off.report.frames.size(), 40u);
    for (const FrameReport& f : on.report.frames) {
        SCOPED_TRACE("frame " + std::to_string(f.index));
        // noise_rms stays the bake's (sigma 0.03, within ~3 % over 5184
        // values); the denoised frame's noise image is several times
        // smaller (DenoiseTest measures 6-7x on its images).
        EXPECT_NEAR(f.noise_rms, 0.03, 0.003);
        EXPECT_GT(f.noise_rms_denoised, 0.0);
        EXPECT_LT(f.noise_rms_denoised, f.noise_rms / 3);
        EXPECT_EQ(off.report.frames[f.index].noise_rms_denoised, 0.0);
    }
    // The stage shows up in the timings (the progress bar's "denoise").
    bool timed = false;
    for (const StageTiming& t : on.report.timings) timed = timed || t.stage == "denoise";
    EXPECT_TRUE(timed);
}

TEST(ImportDenoise, AutoIsOffWithoutNoiseImagesOrForTheBakedReference) {
    const fs::path scratch = test::scratch_dir();
    const ImportResult plain = import_with(bake_in(scratch, "plain", false), DenoiseMode::Auto);
    EXPECT_FALSE(plain.report.denoised);
    ImportOptions baked;
    baked.reference = ReferenceMode::AsBaked;
    const ImportResult as_baked = import_bake(bake_in(scratch, "noisy", true), baked);
    EXPECT_FALSE(as_baked.report.denoised);
}

// A day with no usable frame (all night) has nothing to denoise, asked for
// or not: "on" claimed "every usable frame (0) denoised".
TEST(ImportDenoise, NoUsableFrameIsNothingDenoisedEvenWhenAskedFor) {
    const Bake bake = read_bake(bake_in(test::scratch_dir(), "noisy", true));
    for (const DenoiseMode mode : {DenoiseMode::On, DenoiseMode::Auto}) {
        const DenoiseDecision d = decide_denoise(bake, {}, mode, ReferenceMode::Denoised);
        EXPECT_FALSE(d.apply);
        EXPECT_EQ(d.reason, "off (no usable frames)");
    }
}

TEST(ImportDenoise, OnWithoutNoiseImagesNamesTheFirstFrame) {
    const fs::path dir = bake_in(test::scratch_dir(), "plain", false);
    const std::string message = test::error_of([&] { import_with(dir, DenoiseMode::On); });
    EXPECT_NE(message.find("--denoise on"), std::string::npos) << message;
    EXPECT_NE(message.find("frame 0 (minute 420, 07:00)"), std::string::npos) << message;
    EXPECT_NE(message.find("no noise image"), std::string::npos) << message;
    // The CLI says it in one line and writes nothing.
    const fs::path pack = dir.parent_path() / "refused.pack.exr";
    const test::RunResult cli =
        test::run_cli("import '" + dir.string() + "' -o '" + pack.string() + "' --denoise on");
    EXPECT_NE(cli.exit_code, 0);
    EXPECT_NE(cli.output.find("frame 0 (minute 420, 07:00) has no noise image"), std::string::npos)
        << cli.output;
    EXPECT_FALSE(fs::exists(pack));
}

// The noisy day with screen features as blender_render.py --features writes
// them (docs/manifest.md "features"): a wall meeting the floor at x = 24
// (normals 90 degrees apart) and two albedos.
fs::path bake_with_features(const fs::path& scratch, const std::string& name) {
    const fs::path dir = bake_in(scratch, name, true);
    Manifest m = read_manifest(dir / "manifest.json");
    test::add_wall_floor_features(dir, m);
    write_manifest(dir / "manifest.json", m);
    return dir;
}

TEST(ImportDenoise, TheBakesScreenFeaturesGuideTheDenoiser) {
    const fs::path dir = bake_with_features(test::scratch_dir(), "features");
    const Bake bake = read_bake(dir);
    const DenoiseGuide guide = bake_denoise_guide(bake);
    ASSERT_EQ(guide.features.size(), 2u);
    EXPECT_EQ(guide.features[0].sigma, kFeatureNormalSigma);
    EXPECT_EQ(guide.features[1].sigma, kFeatureAlbedoSigma);
    EXPECT_EQ(guide.features[0].image.pixels, read_image(dir / "features_normal.exr").pixels);
    EXPECT_EQ(guide.features[1].image.pixels, read_image(dir / "features_albedo.exr").pixels);
    // What import denoises (denoise_bake_frames) is the guided filter, bit for
    // bit, and the guide changes it (else the check could not fail).
    Bake denoised = bake;
    denoise_bake_frames(denoised, {3}, {}, {});
    const DenoisedFrame guided =
        denoise_for_judging(bake.indirect[3], bake.noise[3], {}, nullptr, guide);
    const DenoisedFrame plain = denoise_for_judging(bake.indirect[3], bake.noise[3], {});
    EXPECT_EQ(denoised.indirect[3].pixels, guided.indirect.pixels);
    EXPECT_EQ(denoised.noise[3].pixels, guided.noise.pixels);
    EXPECT_NE(plain.indirect.pixels, guided.indirect.pixels);
    // import says so in its notes.
    const ImportResult imported = import_with(dir, DenoiseMode::Auto);
    bool noted = false;
    for (const std::string& n : imported.report.notes)
        noted = noted || n.find("guided by the bake's screen features") != std::string::npos;
    EXPECT_TRUE(noted) << "a note line names the features";
}

std::string read_bytes(const fs::path& path) {
    std::ifstream in(path, std::ios::binary);
    return std::string(std::istreambuf_iterator<char>(in), {});
}

// Renames an RGB EXR's channels B, G, R to names[0..2] (kept in the sorted
// order a channel list needs, so the file stays valid): the list follows
// "channels\0chlist\0" and a 4-byte size; each entry is a one-letter name,
// its NUL and 16 bytes.
void rename_channels(const fs::path& path, const char* names) {
    std::string bytes = read_bytes(path);
    const std::string key("channels\0chlist\0", 16);
    const std::size_t at = bytes.find(key);
    ASSERT_NE(at, std::string::npos);
    const std::size_t first = at + key.size() + 4;
    ASSERT_EQ(bytes.substr(first, 1) + bytes.substr(first + 18, 1) + bytes.substr(first + 36, 1),
              "BGR");
    for (int i = 0; i < 3; ++i) bytes[first + 18 * std::size_t(i)] = names[i];
    std::ofstream(path, std::ios::binary) << bytes;
}

TEST(ImportDenoise, BadFeatureImagesAreNamed) {
    const fs::path scratch = test::scratch_dir();
    const fs::path missing = bake_with_features(scratch, "missing");
    fs::remove(missing / "features_albedo.exr");
    std::string message = test::error_of([&] { import_with(missing, DenoiseMode::Auto); });
    EXPECT_EQ(message, (missing / "features_albedo.exr").string() +
                           ": missing, though the manifest names it (features.albedo); rerun "
                           "sunlapse bake, or import with --denoise off");
    const fs::path small = bake_with_features(scratch, "small");
    write_exr(small / "features_normal.exr", Image(16, 12, 3, 0.0f));
    message = test::error_of([&] { import_with(small, DenoiseMode::Auto); });
    EXPECT_NE(message.find("features_normal.exr: the feature image is 16x12"), std::string::npos)
        << message;
    EXPECT_NE(message.find("frames 48x36"), std::string::npos) << message;
    // A NaN spread through the denoiser, passed the judge, and was named
    // as the pack's non-finite coefficients at the very end.
    const fs::path nan = bake_with_features(scratch, "nan");
    Image normal = read_image(nan / "features_normal.exr");
    normal.at(5, 2, 1) = std::numeric_limits<float>::quiet_NaN();
    write_exr(nan / "features_normal.exr", normal);
    message = test::error_of([&] { import_with(nan, DenoiseMode::Auto); });
    EXPECT_EQ(message, (nan / "features_normal.exr").string() +
                           ": 1 non-finite value in the feature image, first at x 5, y 2 (rerun "
                           "sunlapse bake, or import with --denoise off)");
    // Without R, G, B it was read_image()'s bare "no R, G, B (or Y)
    // channels", naming neither the key nor the way out; a grey one was read
    // as R = G = B and guided the filter by nothing it meant.
    for (const char* names : {"UVW", "UVY"}) {
        const fs::path renamed = bake_with_features(scratch, std::string("renamed_") + names);
        rename_channels(renamed / "features_albedo.exr", names);
        message = test::error_of([&] { import_with(renamed, DenoiseMode::Auto); });
        EXPECT_EQ(message, (renamed / "features_albedo.exr").string() +
                               ": missing R, G, B channels (features.albedo; rerun sunlapse "
                               "bake, or import with --denoise off)")
            << names;
    }
    const fs::path cut = bake_with_features(scratch, "cut");
    const std::string bytes = read_bytes(cut / "features_normal.exr");
    std::ofstream(cut / "features_normal.exr", std::ios::binary)
        << bytes.substr(0, bytes.size() / 2);
    message = test::error_of([&] { import_with(cut, DenoiseMode::Auto); });
    EXPECT_NE(message.find((cut / "features_normal.exr").string() + ": "), std::string::npos)
        << message;
    EXPECT_NE(message.find("(features.normal; rerun sunlapse bake, or import with --denoise off)"),
              std::string::npos)
        << message;
}

}  // namespace
}  // namespace sunlapse
