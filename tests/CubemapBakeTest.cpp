// The cubemap mode end to end (docs/cubemap.md): `sunlapse bake` of a
// "cubemap" spec writes strips of six 90-degree faces from the named camera's
// position, each face oriented as the contract says (checked against Cycles
// renders through blender_reference.py with that face's eye, target and a
// 90-degree field of view), `sunlapse import` packs them as a "cubemap" pack,
// and `sunlapse render --yaw --pitch` of it between keyframes agrees with
// Cycles turned the same way. Tiny: the demo hall, faces of 24 x 24, 16
// samples, 3 frames.
#include <gtest/gtest.h>

#include <cmath>
#include <mutex>

#include "bake_fixture.h"
#include "runtime_quality.h"
#include "sunlapse/cubemap.h"
#include "sunlapse/gltf.h"
#include "sunlapse/image.h"
#include "sunlapse/manifest.h"
#include "sunlapse/pack.h"

namespace sunlapse {
namespace {

namespace fs = std::filesystem;
using test::quoted;

constexpr int kFace = 24;  // N: faces of 24 x 24, strips of 24 x 144
constexpr int kBlock = 4;
constexpr int kSunlitFrame = 1;  // 12:00 on midsummer day (frames at 9:00, 12:00, 15:00)
constexpr int kSamples = 16;     // the frames': two half renders of 8
constexpr int kSkySamples =
    24;  // render.sky_samples: neither 16 nor 8, so the log tells them apart

fs::path write_cubemap_spec(const fs::path& dir, int width, int height) {
    test::TinySpec s;
    s.first_minute = 540, s.last_minute = 900, s.step_minutes = 180;  // 3 frames, sun up
    s.width = width, s.height = height, s.samples = kSamples, s.bounces = 3;
    const fs::path path = test::write_tiny_spec(dir, s);
    std::string text = test::read_text(path);
    const std::string screen = "\"mode\": \"screen\"";
    text.replace(text.find(screen), screen.size(), "\"mode\": \"cubemap\"");
    const std::string bounces = "\"bounces\": 3";
    text.replace(text.find(bounces), bounces.size(),
                 bounces + ", \"sky_samples\": " + std::to_string(kSkySamples));
    std::ofstream(path) << text;
    return path;
}

// One bake for the whole process (its tests share it; CTest runs each test
// in a process of its own, so each bakes into its own scratch folder).
struct Baked {
    fs::path dir;
    test::RunResult result;
};

const Baked& baked() {
    static Baked b;
    static std::once_flag once;
    std::call_once(once, [] {
        b.dir = test::scratch_dir();
        const fs::path spec = write_cubemap_spec(b.dir, kFace, kFace);
        b.result = test::run_cli("bake " + quoted(spec) + " -o " + quoted(b.dir / "bake") +
                                 " --jobs 1 --threads 2");
    });
    return b;
}

class CubemapBake : public ::testing::Test {
  protected:
    void SetUp() override {
        if (!test::have_program("blender"))
            GTEST_SKIP() << "blender is not on PATH (Debian package blender)";
        ASSERT_EQ(baked().result.exit_code, 0) << baked().result.output;
        bake_ = baked().dir / "bake";
        manifest_ = read_manifest(bake_ / "manifest.json");
    }
    // Rows [face N, (face + 1) N) of a strip.
    // Means over blocks of `block` x `block` pixels.
    static Image block_means(const Image& image, int block) {
        Image out(image.width / block, image.height / block, 3);
        for (int y = 0; y < out.height; ++y)
            for (int x = 0; x < out.width; ++x)
                for (int c = 0; c < 3; ++c) {
                    double sum = 0;
                    for (int j = 0; j < block; ++j)
                        for (int i = 0; i < block; ++i)
                            sum += image.at(x * block + i, y * block + j, c);
                    out.at(x, y, c) = float(sum / (block * block));
                }
        return out;
    }
    static Image face_of(const Image& strip, int face) {
        Image out(strip.width, strip.width, 3);
        for (int y = 0; y < out.height; ++y)
            for (int x = 0; x < out.width; ++x)
                for (int c = 0; c < 3; ++c)
                    out.at(x, y, c) = strip.at(x, face * strip.width + y, c);
        return out;
    }
    // A Cycles render of `manifest`'s frame `frame` (its sun + sky at s(t))
    // looking along `forward` from the named camera's position.
    fs::path reference(const fs::path& manifest, int frame, const glm::dvec3& forward,
                       double yfov_degrees, const std::string& size, const std::string& name,
                       const std::string& extra = "") {
        const GltfScene scene = load_gltf(manifest_.scene, /*geometry=*/false);
        const glm::dvec3 eye = glm::dvec3(scene.find_camera(manifest_.camera)->position());
        const glm::dvec3 target = eye + forward;
        auto xyz = [](const glm::dvec3& v) {
            char text[96];
            std::snprintf(text, sizeof text, "%.6f,%.6f,%.6f", v.x, v.y, v.z);
            return std::string(text);
        };
        const fs::path out = baked().dir / (name + ".exr");
        // --eye=... : argparse would take "-5.6,..." for an option.
        const test::RunResult r = test::run_command(
            "blender -b --factory-startup -noaudio -P " +
            quoted(test::source_root() / "bake_scripts" / "blender_reference.py") +
            " -- --manifest " + quoted(manifest) + " --frame " + std::to_string(frame) + " --out " +
            quoted(out) + " --eye=" + xyz(eye) + " --target=" + xyz(target) + " --yfov " +
            std::to_string(yfov_degrees) + " --size " + size + " --samples 64 --threads 2 " +
            extra);
        EXPECT_EQ(r.exit_code, 0) << r.output;
        return out;
    }
    // One face of this bake's frame, 90 degrees.
    fs::path face_reference(int frame, const glm::dvec3& forward, const std::string& name) {
        const std::string n = std::to_string(kFace);
        return reference(bake_ / "manifest.json", frame, forward, 90, n + "x" + n, name);
    }
    fs::path bake_;
    Manifest manifest_;
};

// Each test here bakes in a process of its own (CTest), so what needs the
// bake and little else shares one test.
TEST_F(CubemapBake, EveryImageIsAStripOfSixFacesAndImportsAsACubemapPack) {
    EXPECT_EQ(manifest_.mode, "cubemap");
    EXPECT_EQ(manifest_.width, kFace);
    EXPECT_EQ(manifest_.height, kCubeFaces * kFace);
    ASSERT_FALSE(manifest_.sky.empty());
    std::vector<fs::path> images{bake_ / manifest_.sky};
    for (const ManifestFrame& f : manifest_.frames) {
        ASSERT_FALSE(f.direct.empty()) << "frame " << f.index << " not done";
        images.push_back(bake_ / f.direct);
        images.push_back(bake_ / f.gi);
        // The per-frame noise comes out of the same per-view path as screen frames.
        char noise[32];
        std::snprintf(noise, sizeof noise, "noise/%04d.exr", f.index);
        images.push_back(bake_ / noise);
    }
    for (const fs::path& p : images) EXPECT_EQ(check_exr(p, kFace, kCubeFaces * kFace), "") << p;
    // Every face of the sunlit GI strip has light (the hall is closed: no face
    // looks into the black world), and the work folders are gone.
    const Image gi = read_image(bake_ / manifest_.frames[kSunlitFrame].gi);
    for (int i = 0; i < kCubeFaces; ++i)
        EXPECT_GT(test::mean_of(face_of(gi, i)), 0.0) << "face " << i << " is black";
    for (const auto& entry : fs::directory_iterator(bake_))
        EXPECT_EQ(entry.path().filename().string().rfind(".cubemap-faces-", 0), std::string::npos)
            << entry.path() << " left behind";

    const fs::path pack_path = baked().dir / "hall.pack.exr";
    const test::RunResult r = test::run_cli("import " + quoted(bake_) + " -o " + quoted(pack_path));
    ASSERT_EQ(r.exit_code, 0) << r.output;
    const Pack pack = read_pack(pack_path);
    EXPECT_EQ(pack.mode, "cubemap");
    EXPECT_EQ(pack.width, kFace);
    EXPECT_EQ(pack.height, kCubeFaces * kFace);
    ASSERT_GE(pack.components(), 1);
    for (const Image& b : pack.basis) {
        EXPECT_EQ(b.width, kFace);
        EXPECT_EQ(b.height, kCubeFaces * kFace);
    }
    EXPECT_EQ(pack.sky.height, kCubeFaces * kFace);
}

// Mirror images: what a face with R or U the wrong way round would hold.
Image mirrored(const Image& image, bool mirror_x, bool mirror_y) {
    Image out = image;
    for (int y = 0; y < image.height; ++y)
        for (int x = 0; x < image.width; ++x)
            for (int c = 0; c < 3; ++c)
                out.at(x, y, c) = image.at(mirror_x ? image.width - 1 - x : x,
                                           mirror_y ? image.height - 1 - y : y, c);
    return out;
}

TEST_F(CubemapBake, EachFaceLooksWhereTheContractSays) {
    const ManifestFrame& frame = manifest_.frames[kSunlitFrame];
    const Image strip = quality::sun_and_sky(read_image(bake_ / frame.gi),
                                             read_image(bake_ / manifest_.sky), frame.sky_scale);
    // Compared as 6 x 6 means of 4 x 4 pixels: each mean averages 16 pixels,
    // cutting the 16-sample bake's noise (which alone leaves ~14 dB per pixel
    // at this size) by 4 in amplitude, so what is compared is where the
    // walls, windows and sun patches are, which is what orientation decides.
    std::vector<Image> references;
    for (int i = 0; i < kCubeFaces; ++i)
        references.push_back(
            block_means(quality::read_rgb(face_reference(kSunlitFrame, kCubeFaceAxes[i].forward,
                                                         "face" + std::to_string(i))),
                        kBlock));
    for (int i = 0; i < kCubeFaces; ++i) {
        const Image face = block_means(face_of(strip, i), kBlock);
        const quality::Figures own = quality::compare(face, references[i]);
        // Measured 26.7-33.6 dB over the six faces: what the bake's and the
        // reference's noise leave after the block means. 24 dB leaves room
        // for another machine's Cycles build without letting a wrong view by:
        // on the sunlit faces below, another face or a mirror scores <= 19.2.
        EXPECT_GE(own.psnr_db, 24.0) << "face " << i;
        // The ceiling (+Y) and the near north wall (-Z) are almost uniform at
        // this size, so their mirrors score as well as they do (measured
        // within 1-3 dB): only the faces with sun patches and windows can
        // show a wrong orientation. On those, the right view must beat every
        // other face and every mirror by 6 dB (4x less error energy; measured
        // margins 8.8-15.6 dB).
        const bool structured = i == 0 || i == 1 || i == 3 || i == 4;
        if (!structured) continue;
        for (int j = 0; j < kCubeFaces; ++j) {
            if (j == i) continue;
            EXPECT_GE(own.psnr_db - quality::compare(face, references[j], own.exposure).psnr_db,
                      6.0)
                << "face " << i << " looks more like face " << j << "'s view than its own";
        }
        for (const auto& [mx, my] : {std::pair{true, false}, {false, true}, {true, true}})
            EXPECT_GE(
                own.psnr_db -
                    quality::compare(face, mirrored(references[i], mx, my), own.exposure).psnr_db,
                6.0)
                << "face " << i << " matches its view mirrored" << (mx ? " left-right" : "")
                << (my ? " top-bottom" : "");
    }
}

// How many Cycles renders in `log` finished with `samples` samples: Cycles
// prints "Sample N/N" once when a render of N samples is done.
int renders_finished_with(const std::string& log, int samples) {
    const std::string line =
        "Sample " + std::to_string(samples) + "/" + std::to_string(samples) + "\n";
    int count = 0;
    for (std::size_t at = log.find(line); at != std::string::npos; at = log.find(line, at + 1))
        ++count;
    return count;
}

// render.sky_samples reaches the cubemap's sky: blender_cubemap.py renders the
// sky through blender_render's own render_sky once per face, with the face
// renderer's copy of the manifest's settings, so all six sky faces take the
// sky's samples and every frame face its two half renders of the frames'.
TEST_F(CubemapBake, TheSkyFacesTakeTheSkySamplesAndTheFrameFacesTheirs) {
    EXPECT_EQ(manifest_.sky_samples, kSkySamples);
    std::string log;
    for (const auto& entry : fs::directory_iterator(bake_ / "logs"))
        log += test::read_text(entry.path());
    ASSERT_FALSE(log.empty()) << "no Blender log in " << bake_ / "logs";
    EXPECT_EQ(renders_finished_with(log, kSkySamples), kCubeFaces) << log;
    // 3 sunlit frames x 6 faces x 2 half renders.
    EXPECT_EQ(renders_finished_with(log, kSamples / 2), 3 * kCubeFaces * 2) << log;
    EXPECT_EQ(renders_finished_with(log, kSamples), 0) << log;
}

// The runtime's lookup by view direction against Cycles, end to end: at
// 10:30, between the 9:00 and 12:00 keyframes, the view turned to yaw 135,
// pitch -20 (south-east and down, onto the sunlit floor), 60 degrees.
TEST_F(CubemapBake, RotatedViewBetweenKeyframesMatchesCycles) {
    const fs::path pack_path = baked().dir / "rotated.pack.exr";
    const test::RunResult imported =
        test::run_cli("import " + quoted(bake_) + " -o " + quoted(pack_path));
    ASSERT_EQ(imported.exit_code, 0) << imported.output;
    // Cycles needs the sun at 10:30: a one-frame plan of the same day.
    const fs::path ref_dir = baked().dir / "ref1030";
    fs::create_directories(ref_dir);
    test::TinySpec s;
    s.first_minute = s.last_minute = 630;
    s.width = 32, s.height = 24, s.samples = 64, s.bounces = 3;
    const test::RunResult planned = test::run_cli(
        "plan " + quoted(test::write_tiny_spec(ref_dir, s)) + " -o " + quoted(ref_dir));
    ASSERT_EQ(planned.exit_code, 0) << planned.output;
    const double yaw = 135, pitch = -20;
    const Image cycles = quality::read_rgb(reference(
        ref_dir / "manifest.json", 0, yaw_pitch_direction(yaw, pitch), 60, "32x24", "rotated_ref"));
    auto runtime = [&](double at_yaw, const std::string& name) {
        const fs::path out = baked().dir / (name + ".exr");
        const test::RunResult r = test::run_cli(
            "render " + quoted(pack_path) + " --minute 630 --yaw " + std::to_string(at_yaw) +
            " --pitch " + std::to_string(pitch) + " --yfov 60 --size 32x24 -o " + quoted(out));
        EXPECT_EQ(r.exit_code, 0) << r.output;
        return quality::read_rgb(out);
    };
    const Image rt = runtime(yaw, "rotated");
    const quality::Figures right = quality::compare(rt, cycles);
    // The reference's own noise: Cycles again with another seed.
    const Image cycles_seed1 =
        quality::read_rgb(reference(ref_dir / "manifest.json", 0, yaw_pitch_direction(yaw, pitch),
                                    60, "32x24", "rotated_ref1", "--seed 1"));
    const quality::Figures floor = quality::compare(cycles_seed1, cycles, right.exposure);
    std::printf("reference seed 1 vs 0: %.2f dB, %.1f %% failing\n", floor.psnr_db,
                floor.failing_percent());
    const quality::Figures turned =
        quality::compare(runtime(yaw + 90, "rotated_wrong"), cycles, right.exposure);
    std::printf("rotated view: %.2f dB, %.1f %% failing; turned 90 deg: %.2f dB\n", right.psnr_db,
                right.failing_percent(), turned.psnr_db);
    // At 32 x 24 both sides are noise-dominated, so the bounds are relative
    // to Cycles' own seed-to-seed figures (measured 22.6 dB, 31.5 % failing).
    // The runtime's indirect light comes from the 16-sample bake, 4x the
    // noise variance of a 64-sample render: if all noise were indirect, the
    // error energy would go from 2 to 5 units, -4 dB; 2 dB more allow for
    // interpolating 3 hours between keyframes (measured 19.2 dB, -3.4 dB, as
    // baked; 20.2 dB, -2.4 dB, with the import's denoising and the 24-sample
    // sky).
    EXPECT_GE(right.psnr_db, floor.psnr_db - 6.0);
    // The same noise shows as more failing pixels; measured 38.2 %, 1.21x
    // the reference's own (34.1 %, 1.08x, denoised); 1.5x allows the
    // interpolation as above.
    EXPECT_LE(right.failing_percent(), 1.5 * floor.failing_percent());
    // The lookup follows the view: turned 90 degrees it scores far lower
    // (measured 8.0-8.3 dB, 11-12 dB under the right view).
    EXPECT_GE(right.psnr_db - turned.psnr_db, 6.0) << "the view turned 90 degrees fits as well";
}

// No renderer needed: the spec is refused before anything starts.
TEST(CubemapSpec, NonSquareFacesAreRefusedBeforeRendering) {
    const fs::path dir = test::scratch_dir();
    const fs::path spec = write_cubemap_spec(dir, kFace, kFace + 8);
    const test::RunResult r = test::run_cli("bake " + quoted(spec) + " -o " + quoted(dir / "b"));
    EXPECT_NE(r.exit_code, 0);
    EXPECT_CONTAINS(r.output,
                    "spec.json: image: mode \"cubemap\" needs square faces (width = "
                    "height = the face size N), got 24x32");
    EXPECT_FALSE(fs::exists(dir / "b" / "manifest.json"));
}

}  // namespace
}  // namespace sunlapse
