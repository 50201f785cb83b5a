// The atlas pack's optional sky_environment (docs/atlas.md "The sky in atlas
// views") on the file side (pure: no renderer, no GL): the importer reads
// DIR/sky_environment.exr when it is there and refuses one that is not a
// strip of six square faces of radiance, naming the file; the pack carries
// it through write_pack/read_pack as half floats and refuses it in a pack of
// another mode or of the wrong shape.
#include <gtest/gtest.h>

#include "sunlapse/atlas_import.h"
#include "sunlapse/error.h"
#include "sunlapse/pack.h"
#include "sunlapse/pack_writer.h"
#include "test_support.h"

namespace sunlapse {
namespace {

Image strip(int n, float value) {
    Image image(n, 6 * n, 3);
    for (int y = 0; y < image.height; ++y)
        for (int x = 0; x < n; ++x)
            for (int c = 0; c < 3; ++c) image.at(x, y, c) = value + 0.01f * float(x + y + c);
    return image;
}

// A one-keyframe atlas pack, valid as write_pack() wants it.
Pack atlas_pack() {
    Pack p;
    p.mode = "atlas";
    p.width = 8;
    p.height = 4;
    p.keyframe_minutes = {600};
    p.coefficients = {1.0f};
    p.variance = {1.0f};
    p.basis.push_back(Image(8, 4, 3, 0.5f));
    p.sky = Image(8, 4, 3, 0.25f);
    PackSunSample s;
    s.minute = 600;
    s.irradiance = glm::vec3(700.0f);
    s.sky_scale = 1.0f;
    p.sun.push_back(s);
    return p;
}

TEST(AtlasSkyEnvironment, ABakeWithoutOneHasNone) {
    EXPECT_FALSE(atlas_sky_environment(test::scratch_dir()).has_value());
}

TEST(AtlasSkyEnvironment, TheImporterReadsTheStripAndRefusesWhatIsNotOne) {
    const auto dir = test::scratch_dir();
    const auto path = dir / kAtlasSkyEnvironmentFile;
    write_exr(path, strip(4, 1.0f));
    const std::optional<Image> read = atlas_sky_environment(dir);
    ASSERT_TRUE(read.has_value());
    EXPECT_EQ(read->pixels, strip(4, 1.0f).pixels);

    write_exr(path, Image(4, 20, 3, 1.0f));
    std::string message = test::error_of([&] { atlas_sky_environment(dir); });
    EXPECT_NE(message.find(path.string() + ": 4x20 with 3 channels, not an RGB cubemap strip of "
                                           "six square faces (N x 6N)"),
              std::string::npos)
        << message;

    Image negative = strip(4, 1.0f);
    negative.at(2, 7, 1) = -1.0f;
    write_exr(path, negative);
    message = test::error_of([&] { atlas_sky_environment(dir); });
    EXPECT_NE(message.find(path.string() + ": texel (2, 7) is -1"), std::string::npos) << message;
}

TEST(AtlasSkyEnvironment, ThePackCarriesItAsHalfFloatsInAtlasPacksOnly) {
    const auto dir = test::scratch_dir();
    Pack pack = atlas_pack();
    pack.sky_environment = strip(4, 1.0f);
    write_pack(dir / "with.pack.exr", pack);
    const Pack read = read_pack(dir / "with.pack.exr");
    ASSERT_TRUE(read.sky_environment.has_value());
    Image half = *pack.sky_environment;
    round_to_half(half);
    EXPECT_EQ(read.sky_environment->pixels, half.pixels);
    // Without it the pack is as before: no part, nothing read.
    write_pack(dir / "without.pack.exr", atlas_pack());
    EXPECT_FALSE(read_pack(dir / "without.pack.exr").sky_environment.has_value());

    Pack wrong = atlas_pack();
    wrong.sky_environment = Image(4, 20, 3, 1.0f);
    std::string message = test::error_of([&] { validate_pack(wrong, "p.exr"); });
    EXPECT_NE(message.find("p.exr: part 'sky_environment' is 4x20, not a cubemap strip of six "
                           "square faces (N x 6N)"),
              std::string::npos)
        << message;
    Pack screen = atlas_pack();
    screen.mode = "screen";
    screen.sky_environment = strip(4, 1.0f);
    message = test::error_of([&] { validate_pack(screen, "p.exr"); });
    EXPECT_NE(message.find("p.exr: part 'sky_environment' in a screen pack (atlas packs only)"),
              std::string::npos)
        << message;
}

}  // namespace
}  // namespace sunlapse
