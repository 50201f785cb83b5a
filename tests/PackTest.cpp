// Pack round trip (with half rounding modelled) and every corrupt pack refused.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstring>
#include <fstream>
#include <functional>
#include <glm/geometric.hpp>
#include <iterator>
#include <limits>
#include <nlohmann/json.hpp>
#include <random>
#include <tuple>

#include "sunlapse/basis_quantization.h"
#include "sunlapse/error.h"
#include "sunlapse/pack_coding.h"
#include "sunlapse/pack_layout.h"
#include "sunlapse/pack_writer.h"
#include "sunlapse/reconstruct.h"
#include "test_support.h"

namespace sunlapse {
namespace {

namespace fs = std::filesystem;

Image pattern(int w, int h, float scale) {
    Image image(w, h, 3);
    for (int y = 0; y < h; ++y)
        for (int x = 0; x < w; ++x)
            for (int c = 0; c < 3; ++c)
                image.at(x, y, c) = scale * std::sin(0.37f * x + 0.91f * y + 1.3f * c) + 0.01f * x;
    return image;
}

Pack sample_pack() {
    Pack pack;
    pack.width = 7;
    pack.height = 5;
    pack.camera = "Camera";
    pack.scene = "/scenes/hall.glb";
    pack.scene_hash = "0123456789abcdef";
    pack.keyframe_minutes = {400, 430, 500};
    pack.coefficients = {0.5f, 0.6f, 0.55f, -0.2f, 0.1f, 0.3f};
    pack.variance = {9.0f, 1.0f, 0.01f};
    pack.basis = {pattern(7, 5, 1.0f), pattern(7, 5, 0.123456f)};
    pack.sky = pattern(7, 5, 2.0f);
    for (int m = 400; m <= 500; m += 10)
        pack.sun.push_back({m, glm::normalize(glm::vec3(1.0f, 0.01f * (m - 390), 0.0f)),
                            glm::vec3(0.5f * m, 0.4f * m, 0.3f * m), 0.001f * m});
    return pack;
}

// Rewrites a good pack's file with one header attribute replaced (or removed
// when value is empty), so each corruption is exactly one change.
void rewrite_with(const fs::path& good, const fs::path& bad, const std::string& name,
                  std::optional<ExrAttribute> value, int drop_part = -1) {
    ExrPartsFile file = read_exr_parts(good);
    if (value)
        file.attributes[name] = *value;
    else
        file.attributes.erase(name);
    if (drop_part >= 0) file.parts.erase(file.parts.begin() + drop_part);
    write_exr_parts(bad, file.parts, file.attributes, ExrPixelType::Half);
}

std::string refusal(const fs::path& path) {
    try {
        read_pack(path);
    } catch (const Error& e) {
        return e.what();
    }
    return "(accepted)";
}

class PackFile : public ::testing::Test {
  protected:
    void SetUp() override {
        dir = test::scratch_dir();
        good = dir / "good.pack.exr";
        write_pack(good, sample_pack());
    }
    fs::path dir, good;
};

// A pack whose higher components are noise, as a real bake's are: K = 3 at
// 32 x 24, T = 4, unit-peak basis images, coefficients falling with k.
Pack noisy_basis_pack() {
    Pack pack = sample_pack();
    pack.width = 32;
    pack.height = 24;
    pack.keyframe_minutes = {400, 430, 470, 500};
    pack.coefficients = {20.0f, 22.0f, 21.0f, 18.0f,  // k = 0: the day's light
                         -3.0f, 1.0f,  2.5f,  0.5f,   // k = 1
                         0.4f,  -0.6f, 0.2f,  0.1f};  // k = 2: noise
    pack.variance = {900.0f, 30.0f, 1.0f, 0.1f};
    std::mt19937 rng(7);
    std::normal_distribution<float> gauss(0.0f, 0.3f);
    pack.basis = {pattern(32, 24, 1.0f), pattern(32, 24, 0.7f), Image(32, 24, 3)};
    for (float& v : pack.basis[2].pixels) v = std::clamp(gauss(rng), -1.0f, 1.0f);
    for (Image& b : pack.basis) {
        float peak = 0;
        for (float v : b.pixels) peak = std::max(peak, std::abs(v));
        for (float& v : b.pixels) v /= peak;
    }
    pack.sky = pattern(32, 24, 2.0f);
    return pack;
}

// The rms change basis_quantization.h allows per component term, in the pack's units.
constexpr double kMaxChange = 0.05;

// rms over the keyframes of component k's coefficients.
double coefficient_rms(const Pack& pack, int k) {
    const int T = pack.keyframes();
    double sum = 0;
    for (int t = 0; t < T; ++t)
        sum += std::pow(double(pack.coefficients[std::size_t(k * T + t)]), 2);
    return std::sqrt(sum / T);
}

TEST(QuantizedBasis, EveryTermMovesWithinItsBoundAndTheFileHoldsItExactly) {
    const Pack original = noisy_basis_pack();
    const BasisQuantization q = quantized_basis(original, kMaxChange);
    EXPECT_EQ(q.quantized_components, 3);
    const int T = original.keyframes();
    for (int k = 0; k < 3; ++k) {
        const double rms = coefficient_rms(original, k);
        const Image& b = q.pack.basis[std::size_t(k)];
        for (std::size_t i = 0; i < b.pixels.size(); ++i) {
            const float v = b.pixels[i];
            // Whole multiples of 1 / 2048 within unit peak: exact in half.
            ASSERT_EQ(v * 2048.0f, std::round(v * 2048.0f)) << "k " << k << " value " << i;
            ASSERT_LE(std::abs(v), 1.0f);
            ASSERT_EQ(half_rounded(v), v);
            double squares = 0;
            for (int t = 0; t < T; ++t) {
                const float c = original.coefficients[std::size_t(k * T + t)];
                const double was = double(c) * double(original.basis[std::size_t(k)].pixels[i]);
                const double now = double(q.pack.coefficients[std::size_t(k * T + t)]) * double(v);
                // Half the change x |c| / rms, plus float32 rounding of the
                // product (~1e-6 of 22).
                ASSERT_LE(std::abs(now - was), 0.5 * kMaxChange * std::abs(c) / rms + 1e-5)
                    << "k " << k << " t " << t;
                squares += (now - was) * (now - was);
            }
            // And over the day's keyframes, at most half the change in rms.
            ASSERT_LE(std::sqrt(squares / T), 0.5 * kMaxChange + 1e-5) << "k " << k;
        }
    }
    // Written and read back: exactly the quantised pack (nothing more is lost)...
    const fs::path dir = test::scratch_dir();
    const fs::path path = dir / "quantized.pack.exr";
    write_pack(path, q.pack);
    const Pack read = read_pack(path);
    for (int k = 0; k < 3; ++k)
        EXPECT_EQ(read.basis[std::size_t(k)].pixels, q.pack.basis[std::size_t(k)].pixels);
    EXPECT_EQ(read.coefficients, q.pack.coefficients);
    // ...so every minute, keyframe or between, is within sum_k change / 2 x
    // max_t |c_k(t)| / rms_k of the half-stored original (the terms' bounds
    // add; weights between keyframes are convex combinations of theirs).
    double bound = 0;
    for (int k = 0; k < 3; ++k) {
        double c_max = 0;
        for (int t = 0; t < T; ++t)
            c_max =
                std::max(c_max, std::abs(double(original.coefficients[std::size_t(k * T + t)])));
        bound += 0.5 * kMaxChange * c_max / coefficient_rms(original, k);
    }
    const Pack half = as_stored(original);
    for (double minute : {400.0, 415.0, 430.0, 452.5, 500.0}) {
        const Image a = indirect_at(read, minute), b = indirect_at(half, minute);
        double worst = 0;
        for (std::size_t i = 0; i < a.pixels.size(); ++i)
            worst = std::max(worst, std::abs(double(a.pixels[i]) - double(b.pixels[i])));
        // The terms' bounds, plus half's rounding of the original's values (at
        // most 2^-11 relative of a term of at most 22).
        EXPECT_LE(worst, bound + 22.0 / 2048.0) << "minute " << minute;
        EXPECT_GT(worst, 0.0) << "minute " << minute;  // it did quantise
    }
    // And the noisy component, now a few distinct values, costs far fewer bytes.
    const fs::path half_path = dir / "half.pack.exr";
    write_pack(half_path, original);
    EXPECT_LT(double(fs::file_size(path)), 0.8 * double(fs::file_size(half_path)))
        << fs::file_size(path) << " bytes quantised, " << fs::file_size(half_path) << " as half";
}

TEST(QuantizedBasis, AStepFinerThanTheIntegersGiveLeavesTheComponentAsItWas) {
    const Pack original = noisy_basis_pack();
    // Component 0's coefficients have an rms of 20.6: a change of 22 / 4096
    // asks for a step of 1 / 3840 of its unit peak, finer than n / 2048 can
    // hold. Component 2's rms is 0.38: step 0.014, quantised.
    const BasisQuantization q = quantized_basis(original, 22.0 / 4096.0);
    EXPECT_EQ(q.pack.basis[0].pixels, original.basis[0].pixels);
    EXPECT_NE(q.pack.basis[2].pixels, original.basis[2].pixels);
    EXPECT_EQ(q.quantized_components, 2);
    // No change asked: nothing changes.
    const BasisQuantization none = quantized_basis(original, 0.0);
    EXPECT_EQ(none.quantized_components, 0);
    EXPECT_EQ(none.pack.coefficients, original.coefficients);
}

// The mean over the 5 x 5 around every interior pixel (the span of the
// judge's 5-tap blur) of component k's term change, c_k(t) B_k after minus
// before, at keyframe t; returned as the mean of its magnitude over the image
// (one channel: R).
double local_mean_change(const Pack& before, const Pack& after, int k, int t) {
    const int T = before.keyframes(), w = before.width, h = before.height;
    const float c0 = before.coefficients[std::size_t(k * T + t)];
    const float c1 = after.coefficients[std::size_t(k * T + t)];
    const Image& b0 = before.basis[std::size_t(k)];
    const Image& b1 = after.basis[std::size_t(k)];
    double sum = 0;
    for (int y = 2; y + 2 < h; ++y)
        for (int x = 2; x + 2 < w; ++x) {
            double local = 0;
            for (int dy = -2; dy <= 2; ++dy)
                for (int dx = -2; dx <= 2; ++dx)
                    local += double(c1) * b1.at(x + dx, y + dy, 0) -
                             double(c0) * b0.at(x + dx, y + dy, 0);
            sum += std::abs(local / 25.0);
        }
    return sum / double((w - 4) * (h - 4));
}

TEST(QuantizedSky, ValuesBecomeWholeStepsWithinHalfAStepExactInHalf) {
    const Pack original = noisy_basis_pack();
    const double step = 1.0 / 64.0;
    const Image sky = quantized_sky(original.sky, step);
    ASSERT_EQ(sky.pixels.size(), original.sky.pixels.size());
    int changed = 0;
    for (std::size_t i = 0; i < sky.pixels.size(); ++i) {
        const double n = double(sky.pixels[i]) / step;
        ASSERT_EQ(n, std::round(n)) << "value " << i;
        ASSERT_LE(std::abs(double(sky.pixels[i]) - double(original.sky.pixels[i])),
                  step / 2 + 1e-12)
            << "value " << i;
        ASSERT_EQ(half_rounded(sky.pixels[i]), sky.pixels[i]) << "value " << i;  // |n| <= 2048
        changed += sky.pixels[i] != original.sky.pixels[i];
    }
    EXPECT_GT(changed, 0);
}

TEST(QuantizedSky, AStepThatIsNotAPowerOfTwoIsRefused) {
    const Pack original = noisy_basis_pack();
    for (double step : {0.0, -0.25, 0.3, 3.0 / 64.0}) {
        try {
            quantized_sky(original.sky, step);
            FAIL() << "step " << step << " was accepted";
        } catch (const Error& e) {
            EXPECT_NE(std::string(e.what()).find("power of two"), std::string::npos) << e.what();
        }
    }
}

TEST(QuantizedBasis, DiffusedRoundingKeepsLocalMeansWhereNearestDoesNot) {
    const Pack original = noisy_basis_pack();
    // A coarse change (4, against terms of up to 22): steps of 0.19 of the
    // smooth component 0's unit peak, where rounding to the nearest leaves
    // bands whose local means are off by up to half a step.
    constexpr double kCoarseChange = 4.0;
    const BasisQuantization nearest = quantized_basis(original, kCoarseChange);
    const BasisQuantization diffused =
        quantized_basis(original, kCoarseChange, BasisRounding::Diffused);
    EXPECT_EQ(diffused.quantized_components, 3);
    for (int k = 0; k < 3; ++k) {
        for (float v : diffused.pack.basis[std::size_t(k)].pixels) {
            ASSERT_EQ(v * 2048.0f, std::round(v * 2048.0f)) << "k " << k;
            ASSERT_LE(std::abs(v), 1.0f);
        }
        // The coefficients are the same either way: only the rounding differs.
        for (int t = 0; t < original.keyframes(); ++t)
            EXPECT_EQ(diffused.pack.coefficients[std::size_t(k * 4 + t)],
                      nearest.pack.coefficients[std::size_t(k * 4 + t)]);
    }
    // Component 0 at keyframe 1 (|c| = 22, the largest): the 5 x 5 means of
    // the change, what the judge's blur sees, are smaller diffused: inside
    // the window the carried errors cancel, only those across its edge stay.
    // Measured 0.50 of nearest's here (20 edge pixels against 25 inside at
    // this window); 0.7 leaves room for other patterns, and rounding without
    // carrying (nearest itself) gives 1.
    const double n = local_mean_change(original, nearest.pack, 0, 1);
    const double d = local_mean_change(original, diffused.pack, 0, 1);
    EXPECT_LT(d, 0.7 * n) << "diffused " << d << ", nearest " << n;
    EXPECT_GT(n, 0.05) << "the change is too fine to tell the roundings apart";
    const fs::path path = test::scratch_dir() / "diffused.pack.exr";
    write_pack(path, diffused.pack);
    EXPECT_EQ(read_pack(path).basis[0].pixels, diffused.pack.basis[0].pixels);
}

TEST_F(PackFile, TheHeaderIsWrittenOnceNotOncePerPart) {
    // With K parts the K x T coefficients are the header's bulk; repeated in
    // every part's header they were a fifth of the demo day's pack.
    Pack pack = noisy_basis_pack();
    // Every sun sample a keyframe (11), and 10 components.
    pack.keyframe_minutes.clear();
    pack.variance.clear();
    for (const PackSunSample& s : pack.sun) {
        pack.keyframe_minutes.push_back(s.minute);
        pack.variance.push_back(100.0f / float(pack.keyframe_minutes.size()));
    }
    const std::size_t T = pack.keyframe_minutes.size();
    pack.coefficients.assign(3 * T, 0.25f);
    for (int k = 3; k < 10; ++k) {
        pack.basis.push_back(pack.basis[2]);
        pack.coefficients.insert(pack.coefficients.end(), T, 0.1f);
    }
    const fs::path once = dir / "once.pack.exr", every = dir / "every.pack.exr";
    write_pack(once, pack);
    // The same parts and attributes, the header on every part (as before).
    ExrPartsFile file = read_exr_parts(once);
    write_exr_parts(every, file.parts, file.attributes, ExrPixelType::Half);
    const Pack read = read_pack(once);
    EXPECT_EQ(read.coefficients, pack.coefficients);
    EXPECT_EQ(read.components(), 10);
    // 10 more copies (9 basis parts after the first, and the sky) of the sun
    // table (352 bytes), the minutes, variance and 110 coefficients: > 10 x 700 bytes.
    EXPECT_GT(fs::file_size(every), fs::file_size(once) + 10 * 700)
        << fs::file_size(every) << " against " << fs::file_size(once);
}

TEST_F(PackFile, RoundTripEqualsTheHalfRoundedPack) {
    const Pack original = sample_pack();
    const Pack expected = as_stored(original);
    const Pack read = read_pack(good);
    EXPECT_EQ(read.format_version, kPackFormatVersion);
    EXPECT_EQ(read.mode, "screen");
    EXPECT_EQ(read.camera, original.camera);
    EXPECT_EQ(read.scene, original.scene);
    EXPECT_EQ(read.scene_hash, original.scene_hash);
    EXPECT_EQ(read.width, 7);
    EXPECT_EQ(read.height, 5);
    EXPECT_EQ(read.keyframe_minutes, original.keyframe_minutes);
    // Header floats are 32-bit: exact.
    EXPECT_EQ(read.coefficients, original.coefficients);
    EXPECT_EQ(read.variance, original.variance);
    ASSERT_EQ(read.sun.size(), original.sun.size());
    for (std::size_t s = 0; s < read.sun.size(); ++s) {
        EXPECT_EQ(read.sun[s].minute, original.sun[s].minute);
        EXPECT_EQ(read.sun[s].direction, original.sun[s].direction);
        EXPECT_EQ(read.sun[s].irradiance, original.sun[s].irradiance);
        EXPECT_EQ(read.sun[s].sky_scale, original.sun[s].sky_scale);
    }
    EXPECT_FALSE(read.mean.has_value());
    ASSERT_EQ(read.components(), 2);
    // Images: exactly the half-rounded values, and that rounding is not a no-op.
    EXPECT_EQ(read.basis[0].pixels, expected.basis[0].pixels);
    EXPECT_EQ(read.basis[1].pixels, expected.basis[1].pixels);
    EXPECT_EQ(read.sky.pixels, expected.sky.pixels);
    EXPECT_NE(read.basis[1].pixels, original.basis[1].pixels);
    // And reconstruction from the file equals reconstruction from as_stored().
    EXPECT_EQ(indirect_at(read, 465.0).pixels, indirect_at(expected, 465.0).pixels);
}

TEST_F(PackFile, MeanRoundTrips) {
    Pack pack = sample_pack();
    pack.mean = pattern(7, 5, 0.5f);
    write_pack(dir / "mean.pack.exr", pack);
    const Pack read = read_pack(dir / "mean.pack.exr");
    ASSERT_TRUE(read.mean.has_value());
    EXPECT_EQ(read.mean->pixels, as_stored(pack).mean->pixels);
}

TEST_F(PackFile, NightPackWithNoComponentsRoundTrips) {
    Pack pack = sample_pack();
    pack.keyframe_minutes.clear();
    pack.coefficients.clear();
    pack.variance.clear();
    pack.basis.clear();
    write_pack(dir / "night.pack.exr", pack);
    const Pack read = read_pack(dir / "night.pack.exr");
    EXPECT_EQ(read.components(), 0);
    EXPECT_EQ(read.keyframes(), 0);
    for (float v : indirect_at(read, 720).pixels) EXPECT_EQ(v, 0.0f);
}

TEST_F(PackFile, ValuesBeyondHalfRangeAreClampedNotInfinite) {
    Pack pack = sample_pack();
    pack.sky.pixels[0] = 1e6f;
    write_pack(dir / "bright.pack.exr", pack);
    EXPECT_EQ(read_pack(dir / "bright.pack.exr").sky.pixels[0], 65504.0f);
}

TEST_F(PackFile, TruncatedIsRefused) {
    std::ifstream in(good, std::ios::binary);
    const std::string bytes((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
    for (std::size_t keep :
         {bytes.size() - 1, bytes.size() / 2, std::size_t(100), std::size_t(3)}) {
        const fs::path cut = dir / ("cut" + std::to_string(keep) + ".exr");
        std::ofstream(cut, std::ios::binary).write(bytes.data(), std::streamsize(keep));
        const std::string message = refusal(cut);
        EXPECT_NE(message, "(accepted)") << keep;
        EXPECT_NE(message.find(cut.string()), std::string::npos) << message;
    }
}

TEST_F(PackFile, WrongVersionIsRefused) {
    for (int version : {kOldestPackFormatVersion - 1, kPackFormatVersion + 1}) {
        const fs::path bad = dir / ("v" + std::to_string(version) + ".exr");
        rewrite_with(good, bad, "format_version", ExrAttribute(version));
        EXPECT_NE(refusal(bad).find("format_version " + std::to_string(version)), std::string::npos)
            << refusal(bad);
    }
}

TEST_F(PackFile, MissingAttributeIsRefused) {
    rewrite_with(good, dir / "nomode.exr", "mode", std::nullopt);
    EXPECT_NE(refusal(dir / "nomode.exr").find("missing header attribute 'mode'"),
              std::string::npos);
}

TEST_F(PackFile, DisagreeingCountsAreRefused) {
    rewrite_with(good, dir / "k3.exr", "components", ExrAttribute(3));
    EXPECT_NE(refusal(dir / "k3.exr").find("coefficients"), std::string::npos)
        << refusal(dir / "k3.exr");

    rewrite_with(good, dir / "t4.exr", "keyframe_count", ExrAttribute(4));
    EXPECT_NE(refusal(dir / "t4.exr").find("keyframe_minutes"), std::string::npos);

    rewrite_with(good, dir / "coef.exr", "coefficients", ExrAttribute(std::vector<float>{1, 2, 3}));
    EXPECT_NE(refusal(dir / "coef.exr").find("'coefficients' has 3 values, expected 6"),
              std::string::npos)
        << refusal(dir / "coef.exr");

    rewrite_with(good, dir / "sun.exr", "sun_sky_scale", ExrAttribute(std::vector<float>{0.1f}));
    EXPECT_NE(refusal(dir / "sun.exr").find("sun_sky_scale"), std::string::npos);

    // Header says 2 components, the file holds only basis_1 and sky.
    rewrite_with(good, dir / "nobasis.exr", "mode", ExrAttribute(std::string("screen")), 0);
    EXPECT_NE(refusal(dir / "nobasis.exr").find("missing part 'basis_0'"), std::string::npos)
        << refusal(dir / "nobasis.exr");

    rewrite_with(good, dir / "unsorted.exr", "keyframe_minutes",
                 ExrAttribute(std::vector<float>{400, 500, 430}));
    EXPECT_NE(refusal(dir / "unsorted.exr").find("strictly increasing"), std::string::npos);

    rewrite_with(good, dir / "offtable.exr", "keyframe_minutes",
                 ExrAttribute(std::vector<float>{400, 431, 500}));
    EXPECT_NE(refusal(dir / "offtable.exr").find("keyframe minute 431"), std::string::npos);
}

TEST_F(PackFile, AFlagOtherThanZeroOrOneAndTextWithControlBytesAreRefused) {
    rewrite_with(good, dir / "mean7.exr", "has_mean", ExrAttribute(7));
    EXPECT_NE(refusal(dir / "mean7.exr").find("has_mean 7 must be 0 or 1"), std::string::npos)
        << refusal(dir / "mean7.exr");
    // A NUL inside the mode would cut the message short where it is printed.
    rewrite_with(good, dir / "nul.exr", "mode", ExrAttribute(std::string("atlas\0x", 7)));
    EXPECT_NE(refusal(dir / "nul.exr")
                  .find("header attribute 'mode' holds a control character: 'atlas\\x00x'"),
              std::string::npos)
        << refusal(dir / "nul.exr");
    // DEL prints as nothing: "View\x7fCamera" read as "ViewCamera".
    rewrite_with(good, dir / "del.exr", "camera",
                 ExrAttribute(std::string("View\x7f"
                                          "Camera")));
    EXPECT_NE(refusal(dir / "del.exr")
                  .find("header attribute 'camera' holds a control character: 'View\\x7fCamera'"),
              std::string::npos)
        << refusal(dir / "del.exr");
}

TEST_F(PackFile, HeaderSizeDisagreeingWithPartsIsRefused) {
    rewrite_with(good, dir / "w8.exr", "width", ExrAttribute(8));
    EXPECT_NE(refusal(dir / "w8.exr").find("basis_0 is 7x5, the header says 8x5"),
              std::string::npos)
        << refusal(dir / "w8.exr");
}

// A cubemap pack is a strip of six square faces; one that is not was read,
// shown by info and unpacked, and refused only when the GL upload found it.
TEST_F(PackFile, ACubemapPackThatIsNoStripIsRefused) {
    rewrite_with(good, dir / "cube.exr", "mode", ExrAttribute(std::string("cubemap")));
    EXPECT_NE(refusal(dir / "cube.exr")
                  .find("image size 7x5 is not a cubemap strip of six square faces (N x 6N)"),
              std::string::npos)
        << refusal(dir / "cube.exr");
}

TEST_F(PackFile, AbsurdDimensionsAreRefusedBeforeAllocating) {
    rewrite_with(good, dir / "huge.exr", "width", ExrAttribute(1 << 30));
    EXPECT_NE(refusal(dir / "huge.exr").find("absurd"), std::string::npos)
        << refusal(dir / "huge.exr");

    // A part whose data window claims 100000 x 100000 pixels: patch the first
    // dataWindow attribute (name, type "box2i", size 16, then xMin yMin xMax yMax).
    std::ifstream in(good, std::ios::binary);
    std::string bytes((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
    const std::string key("dataWindow\0box2i\0", 17);
    const std::size_t at = bytes.find(key);
    ASSERT_NE(at, std::string::npos);
    const std::int32_t huge = 99999;
    std::memcpy(&bytes[at + key.size() + 4 + 8], &huge, 4);
    std::memcpy(&bytes[at + key.size() + 4 + 12], &huge, 4);
    const fs::path patched = dir / "window.exr";
    std::ofstream(patched, std::ios::binary).write(bytes.data(), std::streamsize(bytes.size()));
    const std::string message = refusal(patched);
    EXPECT_NE(message, "(accepted)");
    EXPECT_NE(message.find(patched.string()), std::string::npos) << message;
}

TEST_F(PackFile, NotAnExrIsRefused) {
    std::ofstream(dir / "text.exr") << "not an exr at all";
    EXPECT_NE(refusal(dir / "text.exr").find("text.exr"), std::string::npos);
    EXPECT_NE(refusal(dir / "absent.exr").find("no such file"), std::string::npos);
}

TEST(PackValidate, WriterRefusesAnInconsistentPack) {
    Pack pack = sample_pack();
    pack.coefficients.pop_back();
    const fs::path out = test::scratch_dir() / "bad.exr";
    EXPECT_THROW(write_pack(out, pack), Error);
    EXPECT_FALSE(fs::exists(out));
}

TEST(PackLayout, PartNamesRoundTrip) {
    EXPECT_EQ(basis_index_from_part_name(basis_part_name(0)), 0);
    EXPECT_EQ(basis_index_from_part_name(basis_part_name(17)), 17);
    EXPECT_EQ(basis_index_from_part_name("basis_07"), -1);
    EXPECT_EQ(basis_index_from_part_name("basis_"), -1);
    EXPECT_EQ(basis_index_from_part_name("sky"), -1);
}

// Irradiance probes (docs/probes.md): an optional part of the pack.
Pack sample_pack_with_probes() {
    Pack pack = sample_pack();
    PackProbes probes;
    probes.origin = {-1.5f, 0.5f, -2.0f};
    probes.spacing_m = {1.5f, 1.0f, 2.0f};
    probes.counts = {3, 2, 1};
    probes.basis = {pattern(kProbeShCoefficients, 6, 1.0f), pattern(kProbeShCoefficients, 6, 0.3f)};
    probes.coefficients = {0.25f, 0.5f, 0.75f, -0.1f, 0.0f, 0.2f};
    probes.sky = pattern(kProbeShCoefficients, 6, 0.7f);
    pack.probes = probes;
    return pack;
}

TEST_F(PackFile, ProbesRoundTripAsStoredAndPacksWithoutThemHaveNone) {
    const Pack pack = sample_pack_with_probes();
    write_pack(dir / "probes.exr", pack);
    const Pack back = read_pack(dir / "probes.exr");
    const Pack expected = as_stored(pack);
    ASSERT_TRUE(back.probes);
    EXPECT_EQ(back.probes->counts, pack.probes->counts);
    EXPECT_EQ(back.probes->origin, pack.probes->origin);
    EXPECT_EQ(back.probes->spacing_m, pack.probes->spacing_m);
    EXPECT_EQ(back.probes->sh_order, 2);
    EXPECT_EQ(back.probes->coefficients, pack.probes->coefficients);  // 32-bit floats
    ASSERT_EQ(back.probes->components(), 2);
    for (int k = 0; k < 2; ++k)
        EXPECT_EQ(back.probes->basis[std::size_t(k)].pixels,
                  expected.probes->basis[std::size_t(k)].pixels);
    EXPECT_EQ(back.probes->sky.pixels, expected.probes->sky.pixels);
    // Half rounding is what as_stored models: it changed something here.
    EXPECT_NE(expected.probes->sky.pixels, pack.probes->sky.pixels);
    EXPECT_FALSE(read_pack(good).probes);

    // `info` says what it holds, and that a pack without them has none.
    const auto info = test::run_cli("info --json '" + (dir / "probes.exr").string() + "'");
    ASSERT_EQ(info.exit_code, 0) << info.output;
    const nlohmann::json j = nlohmann::json::parse(info.output);
    EXPECT_EQ(j.at("probes").at("count"), pack.probes->count());
    EXPECT_EQ(j.at("probes").at("components"), 2);
    EXPECT_FALSE(nlohmann::json::parse(test::run_cli("info --json '" + good.string() + "'").output)
                     .contains("probes"));
    // A file name that is not UTF-8 was an internal error: its bytes print
    // as U+FFFD in the JSON.
    const fs::path latin1 = dir / "probes_\xe4.exr";
    fs::copy_file(dir / "probes.exr", latin1);
    const auto named = test::run_cli("info --json '" + latin1.string() + "'");
    ASSERT_EQ(named.exit_code, 0) << named.output;
    EXPECT_EQ(nlohmann::json::parse(named.output).at("file"),
              (dir / "probes_\xef\xbf\xbd.exr").string());
    EXPECT_NE(test::run_cli("info '" + good.string() + "'")
                  .output.find("probes           none (added objects take the screen-space light)"),
              std::string::npos);
}

// Each header attribute or part that a corrupt or hand-edited file gets
// wrong, one change at a time: one line naming what is wrong, never a
// crash. (Counts that disagree, versions and truncation are above.)
TEST_F(PackFile, EachWrongAttributeOrPartIsRefusedByName) {
    std::vector<float> sun_minutes;
    for (int m = 400; m <= 500; m += 10) sun_minutes.push_back(float(m));
    std::vector<float> swapped = sun_minutes;
    std::swap(swapped[1], swapped[2]);
    const std::vector<float> too_many(1500, 0.0f);
    const ExrPartsFile file = read_exr_parts(good);
    std::vector<float> direction =
        std::get<std::vector<float>>(file.attributes.at("sun_direction"));
    direction[0] = 2;  // entry 0 is (2, y, 0)
    std::vector<float> irradiance =
        std::get<std::vector<float>>(file.attributes.at("sun_irradiance"));
    irradiance[1] = -1;
    std::vector<float> sky_scale =
        std::get<std::vector<float>>(file.attributes.at("sun_sky_scale"));
    sky_scale[0] = -0.5f;
    const float nan = std::numeric_limits<float>::quiet_NaN();
    const std::vector<std::tuple<std::string, ExrAttribute, std::string>> cases = {
        {"width", std::string("7"), "header attribute 'width' is not an int"},
        {"mode", 1, "header attribute 'mode' is not a string"},
        {"mode", std::string("panorama"), "mode 'panorama' is not screen, cubemap or atlas"},
        {"coefficients", 6, "header attribute 'coefficients' is not a float vector"},
        {"coefficients", std::vector<float>{0.5f, nan, 0.55f, -0.2f, 0.1f, 0.3f},
         "header attribute 'coefficients' has a non-finite value"},
        {"keyframe_minutes", std::vector<float>{400, 430.5f, 500},
         "keyframe_minutes value 430.5 is not a whole minute of the day (0..1440)"},
        {"keyframe_minutes", std::vector<float>{400, 430, 1500},
         "keyframe_minutes value 1500 is not a whole minute of the day (0..1440)"},
        {"variance", std::vector<float>{9, 1, -0.01f}, "variance[2] is negative or non-finite"},
        {"variance", std::vector<float>{1, 9, 0.01f}, "variance is not in descending order at 1"},
        {"components", -1,
         "components -1 and keyframe_count 3 are impossible (need 0 <= K <= T <= 1441)"},
        {"sun_minutes", 11, "header attribute 'sun_minutes' is not a float vector"},
        {"sun_minutes", too_many, "sun table has 1500 entries, more than a day's minutes"},
        {"sun_minutes", swapped, "sun table entry 2: minutes are not strictly increasing"},
        {"sun_direction", direction, "sun table entry 0: direction is not a unit vector"},
        {"sun_irradiance", irradiance, "sun table entry 0: irradiance is negative or non-finite"},
        {"sun_sky_scale", sky_scale, "sun table entry 0: sky_scale is negative or non-finite"},
        {"has_mean", 1, "missing part 'mean' (header has_mean = 1)"},
    };
    for (const auto& [name, value, expected] : cases) {
        SCOPED_TRACE(name + ": " + expected);
        const fs::path bad = dir / "bad.exr";
        rewrite_with(good, bad, name, value);
        EXPECT_EQ(refusal(bad), bad.string() + ": " + expected);
    }

    // The parts: the sky missing, with an alpha channel, or not finite.
    const auto sky_at = std::find_if(file.parts.begin(), file.parts.end(),
                                     [](const ExrPart& part) { return part.name == "sky"; });
    ASSERT_NE(sky_at, file.parts.end());
    const auto rewritten = [&](const std::function<void(ExrPartsFile&, ExrPart&)>& change) {
        ExrPartsFile copy = file;
        change(copy, copy.parts[std::size_t(sky_at - file.parts.begin())]);
        const fs::path bad = dir / "bad_part.exr";
        write_exr_parts(bad, copy.parts, copy.attributes, ExrPixelType::Half);
        return refusal(bad).substr(bad.string().size() + 2);
    };
    EXPECT_EQ(rewritten([&](ExrPartsFile& f, ExrPart&) {
                  f.parts.erase(f.parts.begin() + (sky_at - file.parts.begin()));
              }),
              "missing part 'sky'");
    EXPECT_EQ(rewritten([](ExrPartsFile&, ExrPart& sky) {
                  Image rgba(sky.image.width, sky.image.height, 4, 1.0f);
                  sky.image = rgba;
              }),
              "sky has 4 channels, expected RGB");
    EXPECT_EQ(rewritten([](ExrPartsFile&, ExrPart& sky) {
                  sky.image.at(3, 2, 1) = std::numeric_limits<float>::infinity();
              }),
              "sky has non-finite pixels");
}

TEST_F(PackFile, InconsistentProbesAreRefused) {
    const fs::path with = dir / "with_probes.exr";
    write_pack(with, sample_pack_with_probes());
    auto refused = [&](const std::string& name, std::optional<ExrAttribute> value,
                       int drop_part = -1) {
        const fs::path bad = dir / ("bad_" + name + ".exr");
        rewrite_with(with, bad, name, value, drop_part);
        return refusal(bad);
    };
    EXPECT_NE(refused("probe_counts", std::vector<float>{3, 2, 5000})
                  .find("probe_counts value 5000 is not a count in 1..4096"),
              std::string::npos);
    EXPECT_NE(
        refused("probe_counts", std::vector<float>{64, 64, 2}).find("8192 probes, more than 4096"),
        std::string::npos);
    // 3 x 2 x 2 = 12 probes, but the images have 6 rows.
    EXPECT_NE(refused("probe_counts", std::vector<float>{3, 2, 2})
                  .find("probe_basis_0 is 9x6, the header says 9x12"),
              std::string::npos)
        << refused("probe_counts", std::vector<float>{3, 2, 2});
    EXPECT_NE(refused("probe_coefficients", std::vector<float>{1, 2})
                  .find("'probe_coefficients' has 2 values, expected 6"),
              std::string::npos);
    EXPECT_NE(refused("probe_components", ExrAttribute(4))
                  .find("probe_components 4 is impossible (need 0 <= Kp <= 3 keyframes)"),
              std::string::npos);
    EXPECT_NE(refused("probe_spacing", std::vector<float>{1.5f, -1.0f, 2.0f})
                  .find("probe spacing must be positive"),
              std::string::npos);
    EXPECT_NE(refused("probe_origin", std::vector<float>{0, 3e7f, 0})
                  .find("probe origin is non-finite or absurd"),
              std::string::npos);
    EXPECT_NE(
        refused("probe_sh_order", ExrAttribute(3)).find("probe SH order 3, this build reads 2"),
        std::string::npos);
    EXPECT_NE(refused("probe_origin", std::nullopt).find("missing header attribute 'probe_origin'"),
              std::string::npos);
    // Parts: basis_0, basis_1, sky, probe_basis_0, probe_basis_1, probe_sky.
    EXPECT_NE(
        refused("mode", ExrAttribute(std::string("screen")), 5).find("missing part 'probe_sky'"),
        std::string::npos);
    EXPECT_NE(refused("mode", ExrAttribute(std::string("screen")), 3)
                  .find("missing part 'probe_basis_0'"),
              std::string::npos);
    // Probe parts in a pack whose header has no probes.
    EXPECT_NE(refused("probe_components", std::nullopt).find("unexpected or repeated part"),
              std::string::npos);
}

// --- Integer coding (format version 2, sunlapse/pack_coding.h) ---

// Bit for bit: a zero read back as -0 compares equal as a float but is not
// what was written.
::testing::AssertionResult same_bits(const std::vector<float>& a, const std::vector<float>& b) {
    if (a.size() != b.size()) return ::testing::AssertionFailure() << "sizes differ";
    for (std::size_t i = 0; i < a.size(); ++i)
        if (std::memcmp(&a[i], &b[i], sizeof(float)) != 0)
            return ::testing::AssertionFailure()
                   << "value " << i << ": " << a[i] << " against " << b[i];
    return ::testing::AssertionSuccess();
}

// A quantised pack as the importer writes one: every basis value a whole
// multiple of 1/2048 within unit peak, the light warm (red 1.4 x green, blue
// 0.55 x, plus noise of a few steps), the sky whole multiples of 1/32.
Pack quantized_warm_pack() {
    Pack pack = noisy_basis_pack();
    std::mt19937 rng(11);
    std::uniform_int_distribution<int> jitter(-3, 3);
    for (Image& b : pack.basis)
        for (std::size_t p = 0; p < b.pixel_count(); ++p) {
            const float g = std::round(b.pixels[3 * p + 1] * 400.0f);
            const float rgb[3] = {std::round(1.4f * g) + float(jitter(rng)), g,
                                  std::round(0.55f * g) + float(jitter(rng))};
            for (int c = 0; c < 3; ++c) b.pixels[3 * p + c] = rgb[c] / 2048.0f;
        }
    for (float& v : pack.sky.pixels) v = std::round(std::abs(v) * 32.0f * 8.0f) / 32.0f;
    return pack;
}

TEST_F(PackFile, AQuantisedPackIsStoredAsColourPredictedIntegersAndReadBackExactly) {
    const Pack pack = quantized_warm_pack();
    const fs::path coded = dir / "coded.pack.exr";
    write_pack(coded, pack);
    const Pack read = read_pack(coded);
    EXPECT_EQ(read.format_version, 2);
    // As stored: the same values, and zeros as +0 (std::round leaves -0 here).
    const Pack stored = as_stored(pack);
    for (int k = 0; k < pack.components(); ++k)
        EXPECT_TRUE(
            same_bits(read.basis[std::size_t(k)].pixels, stored.basis[std::size_t(k)].pixels))
            << k;
    EXPECT_TRUE(same_bits(read.sky.pixels, stored.sky.pixels));

    // On disk: every part coded; its channels span fewer than 1024 steps, so
    // its values are all integers of [1024, 2048), the range ZIP follows.
    const ExrPartsFile file = read_exr_parts(coded);
    ASSERT_EQ(file.parts.size(), 4u);
    for (const ExrPart& part : file.parts) {
        const auto it = file.attributes.find(integer_coding_attribute(part.name));
        ASSERT_NE(it, file.attributes.end()) << part.name;
        const auto& coding = std::get<std::vector<float>>(it->second);
        ASSERT_EQ(coding.size(), 6u);
        EXPECT_EQ(coding[0], part.name == "sky" ? 1.0f / 32.0f : 1.0f / 2048.0f) << part.name;
        for (float v : part.image.pixels) {
            ASSERT_GE(v, 1024.0f) << part.name;
            ASSERT_LT(v, 2048.0f) << part.name;
            ASSERT_EQ(v, std::floor(v)) << part.name;
        }
    }
    // The ratios found are the light's (sixteenths nearest 1.4 and 0.55), for
    // the components that carry light (the third is noise, but quantised too).
    const auto& first = std::get<std::vector<float>>(file.attributes.at("integer_coding_basis_0"));
    EXPECT_EQ(first[1], 1.375f);
    EXPECT_EQ(first[2], 0.5625f);

    // The same values stored as they are (the version 1 layout) take more
    // room: the prediction leaves red and blue their few steps of noise.
    const fs::path plain = dir / "plain.pack.exr";
    write_exr_parts(plain,
                    {{"basis_0", pack.basis[0]},
                     {"basis_1", pack.basis[1]},
                     {"basis_2", pack.basis[2]},
                     {"sky", pack.sky}},
                    [&] {
                        ExrAttributes a = file.attributes;
                        for (const ExrPart& part : file.parts)
                            a.erase(integer_coding_attribute(part.name));
                        return a;
                    }());
    EXPECT_EQ(read_pack(plain).basis[1].pixels, pack.basis[1].pixels);
    EXPECT_LT(fs::file_size(coded), fs::file_size(plain))
        << fs::file_size(coded) << " coded, " << fs::file_size(plain) << " plain";
}

TEST(PackStorage, EveryZeroIsStoredAsPlusZero) {
    // -0 and a value that half rounds to -0: the same to any sum, a different
    // half to ZIP (7 % of the demo day's quantised pack as version 1).
    Pack pack = sample_pack();
    pack.basis[0].pixels[0] = -0.0f;
    pack.basis[0].pixels[1] = -1e-9f;
    const Pack stored = as_stored(pack);
    EXPECT_EQ(stored.basis[0].pixels[0], 0.0f);
    EXPECT_FALSE(std::signbit(stored.basis[0].pixels[0]));
    EXPECT_FALSE(std::signbit(stored.basis[0].pixels[1]));
}

TEST_F(PackFile, AChannelWiderThan1024StepsIsCodedWithItsManyDarkValuesInTheUpperRange) {
    // A sky as the demo's: a dark room (green 0-100 steps of 1/32) and a
    // bright window in one corner (up to 1500 steps), red and blue warm and
    // cool shares of it.
    Pack pack = quantized_warm_pack();
    Image& sky = pack.sky;
    for (int y = 0; y < sky.height; ++y)
        for (int x = 0; x < sky.width; ++x) {
            const bool window = x < 6 && y < 5;
            const float g = window ? float(1000 + 100 * x + 20 * y) : float((7 * x + 3 * y) % 100);
            const float rgb[3] = {std::round(0.8f * g) + float((x + y) % 3), g,
                                  std::round(1.3f * g)};
            for (int c = 0; c < 3; ++c) sky.at(x, y, c) = rgb[c] / 32.0f;
        }
    const fs::path path = dir / "wide.pack.exr";
    write_pack(path, pack);
    EXPECT_TRUE(same_bits(read_pack(path).sky.pixels, sky.pixels));
    const ExrPartsFile file = read_exr_parts(path);
    const auto& coding = std::get<std::vector<float>>(file.attributes.at("integer_coding_sky"));
    // The integers negated (the dark room at the top of the range), step 1/32.
    EXPECT_EQ(coding[0], -1.0f / 32.0f);
    const Image& stored = std::find_if(file.parts.begin(), file.parts.end(), [](const ExrPart& p) {
                              return p.name == "sky";
                          })->image;
    std::size_t upper = 0;
    for (std::size_t p = 0; p < stored.pixel_count(); ++p) {
        const float g = stored.pixels[3 * p + 1];
        ASSERT_GE(g, 0.0f);
        ASSERT_LT(g, 2048.0f);
        upper += g >= 1024.0f;
    }
    // 30 of the 768 pixels are the window; the rest (738) sit in [1024, 2048),
    // as do the window's darkest (green < 1024 steps above the room's darkest).
    EXPECT_GE(upper, 738u);
    // Wider than 2048 steps: stored as it is.
    sky.at(0, 0, 1) = 2100.0f / 32.0f;
    write_pack(path, pack);
    EXPECT_EQ(read_exr_parts(path).attributes.count("integer_coding_sky"), 0u);
    EXPECT_TRUE(same_bits(read_pack(path).sky.pixels, sky.pixels));
}

TEST_F(PackFile, ValuesThatAreNotFewWholeStepsAreStoredAsTheyAre) {
    // The sample pack's halves (steps down to 2^-24) and a quantised image
    // whose red spans 2201 steps of 1/2048 beyond its prediction from a black
    // green (the coding takes fewer than 2048): neither is coded.
    Pack pack = sample_pack();
    pack.basis[1] = Image(7, 5, 3);
    for (std::size_t p = 0; p < pack.basis[1].pixel_count(); ++p)
        pack.basis[1].pixels[3 * p] = float(int(p % 2) * 2201 - 1100) / 2048.0f;
    const fs::path path = dir / "uncoded.pack.exr";
    write_pack(path, pack);
    const ExrPartsFile file = read_exr_parts(path);
    for (const ExrPart& part : file.parts)
        EXPECT_EQ(file.attributes.count(integer_coding_attribute(part.name)), 0u) << part.name;
    const Pack read = read_pack(path);
    EXPECT_TRUE(same_bits(read.basis[1].pixels, pack.basis[1].pixels));
    EXPECT_TRUE(same_bits(read.basis[0].pixels, as_stored(pack).basis[0].pixels));
}

TEST_F(PackFile, AVersionOnePackStillReads) {
    // The sample pack codes nothing, so its file with version 1 in the header
    // is a version 1 pack (scanline parts are read as well as tiles).
    const fs::path v1 = dir / "v1.pack.exr";
    rewrite_with(good, v1, "format_version", ExrAttribute(1));
    const Pack read = read_pack(v1);
    EXPECT_EQ(read.format_version, 1);
    EXPECT_EQ(read.basis[1].pixels, as_stored(sample_pack()).basis[1].pixels);
}

TEST_F(PackFile, ABadIntegerCodingIsRefusedNamingThePart) {
    const fs::path coded = dir / "coded.pack.exr";
    write_pack(coded, quantized_warm_pack());
    const std::string name = "integer_coding_basis_1";
    const auto coding = std::get<std::vector<float>>(read_exr_parts(coded).attributes.at(name));
    auto with = [&](int i, float v) {
        std::vector<float> c = coding;
        c[std::size_t(i)] = v;
        return ExrAttribute(c);
    };
    auto refused = [&](const std::string& what, std::optional<ExrAttribute> value,
                       const std::string& attribute) {
        const fs::path bad = dir / ("bad_coding_" + what + ".exr");
        rewrite_with(coded, bad, attribute, value);
        return refusal(bad);
    };
    auto expect = [](const std::string& message, const std::string& wanted) {
        EXPECT_NE(message.find(wanted), std::string::npos) << message;
    };
    expect(refused("size", std::vector<float>{1.0f / 2048}, name),
           "part 'basis_1': integer coding has 1 values, expected 6");
    expect(refused("step", with(0, 3.0f / 2048), name),
           "part 'basis_1': integer coding step 0.00146484 is not a power of two");
    expect(refused("ratio", with(1, 0.3f), name),
           "integer coding colour ratio 0.3 is not a sixteenth in [-16, 16]");
    expect(refused("offset", with(4, 1100.5f), name),
           "integer coding offset 1100.5 is not an integer");
    // An offset the reader accepts (within 2^24) that takes the integers past
    // what float holds exactly.
    expect(refused("far", with(4, -16777216.0f), name),
           "part 'basis_1': coded value at pixel (0, 0) decodes beyond 2^24 steps");
    expect(refused("nan", with(2, std::numeric_limits<float>::quiet_NaN()), name),
           "part 'basis_1': integer coding has a non-finite value");
    expect(refused("type", ExrAttribute(std::string("x")), name),
           "header attribute 'integer_coding_basis_1' is not a float vector");
    // A coded part with an alpha channel: its integers are not RGB.
    ExrPartsFile rgba = read_exr_parts(coded);
    for (ExrPart& part : rgba.parts)
        if (part.name == "basis_1") {
            Image four(part.image.width, part.image.height, 4, 0.0f);
            for (std::size_t p = 0; p < part.image.pixel_count(); ++p)
                for (int c = 0; c < 3; ++c) four.pixels[p * 4 + c] = part.image.pixels[p * 3 + c];
            part.image = four;
        }
    write_exr_parts(dir / "bad_coding_rgba.exr", rgba.parts, rgba.attributes, ExrPixelType::Half);
    expect(refusal(dir / "bad_coding_rgba.exr"),
           "part 'basis_1': integer coding on a part with 4 channels");
    expect(refused("orphan", coding, "integer_coding_basis_7"),
           "header attribute 'integer_coding_basis_7' codes a part the pack does not have");
    // A version 1 reader would take the stored integers for light; this build
    // refuses codings in a pack that says it is version 1.
    expect(refused("version", ExrAttribute(1), "format_version"),
           "' in a version 1 pack, which codes no part");
}

TEST_F(PackFile, ACodedValueOutsideItsRangeIsRefusedNamingThePixel) {
    const fs::path coded = dir / "coded.pack.exr";
    write_pack(coded, quantized_warm_pack());
    ExrPartsFile file = read_exr_parts(coded);
    file.parts[1].image.at(5, 3, 0) = 2048.0f;  // part basis_1, red
    const fs::path bad = dir / "out_of_range.exr";
    write_exr_parts(bad, file.parts, file.attributes);
    const std::string message = refusal(bad);
    EXPECT_NE(message.find("part 'basis_1': coded value 2048 at pixel (5, 3) is not an "
                           "integer in [0, 2048)"),
              std::string::npos)
        << message;
}

}  // namespace
}  // namespace sunlapse
