// `sunlapse bake --adaptive` on a tiny real Blender day of the demo hall: the
// ends are rendered, every rendered frame is valid, and the result imports
// (frames not rendered are read as such). How MANY frames it saves is not
// asserted: on this tiny bake (75-minute steps, 16 samples) every middle frame
// differs visibly from its interpolation, so the bisection renders all of them
// (measured: 9 of 9, with each middle frame judged beyond its own noise band
// as the importer judges, so the steps themselves are too coarse). The
// bisection's savings are tested with a fake renderer in KeyframesTest
// (AdaptiveBake.*), its judge without a renderer in AdaptiveJudgeTest; the
// judge denoises guided by the features the sky batch renders; the
// demo day at 5-minute steps is measured in docs/adaptive.md.
#include <gtest/gtest.h>

#include <iostream>
#include <nlohmann/json.hpp>

#include "bake_fixture.h"
#include "sunlapse/pack.h"

namespace sunlapse {
namespace {

namespace fs = std::filesystem;
using namespace sunlapse::test;

TEST(AdaptiveBake, RendersFewerFramesAndImports) {
    if (!have_program("blender")) GTEST_SKIP() << "blender is not on PATH (Debian package blender)";
    const fs::path dir = scratch_dir();
    TinySpec spec;
    spec.first_minute = 420;  // 07:00 to 17:00 local summer time, all sunlit
    spec.last_minute = 1020;
    spec.step_minutes = 75;  // 9 frames
    const fs::path bake = dir / "bake";
    const RunResult baked = run_cli("bake " + quoted(write_tiny_spec(dir, spec)) + " -o " +
                                    quoted(bake) + " --jobs 2 --adaptive");
    ASSERT_EQ(baked.exit_code, 0) << baked.output;
    const auto manifest = nlohmann::json::parse(read_text(bake / "manifest.json"));
    ASSERT_EQ(manifest["frames"].size(), 9u);
    int rendered = 0;
    for (const auto& frame : manifest["frames"])
        if (!frame["gi"].get<std::string>().empty()) ++rendered;
    // The two ends and at least the first middle.
    EXPECT_GE(rendered, 3);
    std::cout << "bake --adaptive rendered " << rendered << " of 9 frames\n";
    EXPECT_FALSE(manifest["frames"][0]["gi"].get<std::string>().empty());
    EXPECT_FALSE(manifest["frames"][8]["gi"].get<std::string>().empty());
    // The screen features come with the sky, in the first batch, so the judge
    // of the middle frames denoises guided by them, as the import will.
    EXPECT_EQ(manifest["features"]["normal"], "features_normal.exr");
    EXPECT_NE(baked.output.find("judging with denoise on"), std::string::npos) << baked.output;
    EXPECT_NE(baked.output.find("guided by the bake's screen features"), std::string::npos)
        << baked.output;
    // Each level says what it decided: the first judges the one middle frame
    // of the run's two ends (frame 4).
    EXPECT_NE(baked.output.find("level 1: 1 middle frame judged, "), std::string::npos)
        << baked.output;
    EXPECT_NE(baked.output.find("bake --adaptive: the ends: 2/2"), std::string::npos)
        << baked.output;

    const fs::path pack = dir / "hall.pack.exr";
    const RunResult imported = run_cli("import " + quoted(bake) + " -o " + quoted(pack));
    ASSERT_EQ(imported.exit_code, 0) << imported.output;
    if (rendered < 9) {
        EXPECT_NE(imported.output.find("not rendered"), std::string::npos) << imported.output;
    }
    const Pack p = read_pack(pack);
    EXPECT_EQ(p.sun.size(), 9u);
    EXPECT_LE(p.keyframes(), rendered);
}

}  // namespace
}  // namespace sunlapse
