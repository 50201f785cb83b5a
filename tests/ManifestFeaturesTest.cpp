// The manifest's optional "features" key (docs/manifest.md): written only
// when a bake has screen features, read back as it was written, and a bad
// value refused in one line naming the key.
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <functional>
#include <nlohmann/json.hpp>
#include <string>

#include "sunlapse/manifest.h"
#include "test_support.h"

namespace fs = std::filesystem;
using namespace sunlapse;

namespace {

Manifest one_frame() {
    Manifest m;
    m.spec_hash = "test";
    m.scene = "/scenes/hall.glb";
    m.camera = "ViewCamera";
    m.mode = "screen";
    m.date = "2024-06-21";
    m.width = 8;
    m.height = 6;
    m.renderer = "blender";
    m.samples = 4;
    m.bounces = 1;
    m.renderer_version = "test";
    ManifestFrame f;
    f.minute = 780;
    m.frames.push_back(f);
    return m;
}

nlohmann::json json_of(const fs::path& path) {
    std::ifstream in(path);
    return nlohmann::json::parse(in);
}

TEST(ManifestFeatures, RoundTripAndAbsentWithoutFeatures) {
    const fs::path dir = test::scratch_dir();
    Manifest m = one_frame();
    write_manifest(dir / "none.json", m);
    EXPECT_FALSE(json_of(dir / "none.json").contains("features"));
    EXPECT_EQ(read_manifest(dir / "none.json").features_normal, "");
    m.features_normal = "features_normal.exr";
    m.features_albedo = "features_albedo.exr";
    write_manifest(dir / "with.json", m);
    EXPECT_EQ(json_of(dir / "with.json")["features"]["normal"], "features_normal.exr");
    const Manifest back = read_manifest(dir / "with.json");
    EXPECT_EQ(back.features_normal, "features_normal.exr");
    EXPECT_EQ(back.features_albedo, "features_albedo.exr");
}

TEST(ManifestFeatures, BadValuesAreRefusedNamingTheKey) {
    const fs::path dir = test::scratch_dir();
    Manifest m = one_frame();
    m.features_normal = "features_normal.exr";
    m.features_albedo = "features_albedo.exr";
    write_manifest(dir / "good.json", m);
    const nlohmann::json good = json_of(dir / "good.json");
    const auto message_for = [&](const nlohmann::json& features) {
        nlohmann::json j = good;
        j["features"] = features;
        const fs::path path = dir / "bad.json";
        std::ofstream(path) << j.dump(2);
        return test::error_of([&] { read_manifest(path); });
    };
    std::string message = message_for("features_normal.exr");
    EXPECT_NE(message.find("features"), std::string::npos) << message;
    EXPECT_NE(message.find("must be an object"), std::string::npos) << message;
    message = message_for({{"normal", "features_normal.exr"}});
    EXPECT_NE(message.find("albedo"), std::string::npos) << message;
    message = message_for({{"normal", "../elsewhere/n.exr"}, {"albedo", "features_albedo.exr"}});
    EXPECT_NE(message.find("features.normal"), std::string::npos) << message;
    EXPECT_NE(message.find("inside the bake folder"), std::string::npos) << message;
}

// Every file a manifest names is read (and resumed into) as DIR / name, so
// each must stay inside the bake folder: a frame's images, its probes, the
// sky. Before, only the atlas scene and the features were checked, and a
// frame's "gi": "../../elsewhere.exr" was read from outside.
TEST(ManifestFeatures, EveryFileItNamesStaysInsideTheBakeFolder) {
    const fs::path dir = test::scratch_dir();
    write_manifest(dir / "good.json", one_frame());
    const nlohmann::json good = json_of(dir / "good.json");
    const fs::path path = dir / "bad.json";
    const auto message_for = [&](const std::function<void(nlohmann::json&)>& change) {
        nlohmann::json j = good;
        change(j);
        std::ofstream(path) << j.dump(2);
        return test::error_of([&] { read_manifest(path); });
    };
    EXPECT_EQ(
        message_for([](nlohmann::json& j) { j["frames"][0]["gi"] = "../elsewhere.exr"; }),
        path.string() +
            ": frames[0].gi: must be a path inside the bake folder, got \"../elsewhere.exr\"");
    EXPECT_EQ(
        message_for([](nlohmann::json& j) { j["frames"][0]["direct"] = "direct/../../x.exr"; }),
        path.string() +
            ": frames[0].direct: must be a path inside the bake folder, got "
            "\"direct/../../x.exr\"");
    EXPECT_EQ(
        message_for([](nlohmann::json& j) { j["frames"][0]["noise"] = "/tmp/noise.exr"; }),
        path.string() +
            ": frames[0].noise: must be a path inside the bake folder, got \"/tmp/noise.exr\"");
    EXPECT_EQ(message_for([](nlohmann::json& j) { j["sky"] = "/etc/sky.exr"; }),
              path.string() + ": sky: must be a path inside the bake folder, got \"/etc/sky.exr\"");
    EXPECT_NO_THROW(read_manifest(dir / "good.json"));
}

// An integer beyond a long long is quoted as written: read as one,
// 18446744073709551615 was -1.
TEST(ManifestFeatures, AnIntegerOutOfRangeIsQuotedAsWritten) {
    const fs::path dir = test::scratch_dir();
    write_manifest(dir / "good.json", one_frame());
    nlohmann::json j = json_of(dir / "good.json");
    j["width"] = 18446744073709551615ull;
    const fs::path path = dir / "bad.json";
    std::ofstream(path) << j.dump(2);
    EXPECT_EQ(test::error_of([&] { read_manifest(path); }),
              path.string() + ": width: out of range, got 18446744073709551615");
}

}  // namespace
