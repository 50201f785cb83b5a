// `sunlapse bake --adaptive` on a tiny real Blender day of the demo hall: the
// ends are rendered, every rendered frame is valid, fewer than all frames are
// rendered where the light changes slowly, and the result imports (frames
// not rendered are read as such). At 5-minute steps around 11:00 the first
// middle frame passes (measured 2026-12-14: 3 of 9 frames rendered, the
// middle accepted); at 75-minute steps over the day every middle differed
// visibly, so the bisection rendered all 9 and saved nothing to test. How
// many it saves on a real day is measured in docs/adaptive.md; the
// bisection's logic is tested with a fake renderer in KeyframesTest
// (AdaptiveBake.*), its judge without a renderer in AdaptiveJudgeTest; the
// judge denoises guided by the features the sky batch renders.
#include <gtest/gtest.h>

#include <iostream>
#include <nlohmann/json.hpp>

#include "bake_fixture.h"
#include "sunlapse/pack.h"

namespace sunlapse {
namespace {

namespace fs = std::filesystem;
using namespace sunlapse::test;

TEST(AdaptiveBake, RendersFewerFramesAndImportsTheRest) {
    if (!have_program("blender")) GTEST_SKIP() << "blender is not on PATH (Debian package blender)";
    const fs::path dir = scratch_dir();
    TinySpec spec;
    spec.first_minute = 660;  // 11:00 to 11:40 local summer time, near noon
    spec.last_minute = 700;
    spec.step_minutes = 5;  // 9 frames
    const fs::path bake = dir / "bake";
    const RunResult baked = run_cli("bake " + quoted(write_tiny_spec(dir, spec)) + " -o " +
                                    quoted(bake) + " --jobs 2 --adaptive");
    ASSERT_EQ(baked.exit_code, 0) << baked.output;
    const auto manifest = nlohmann::json::parse(read_text(bake / "manifest.json"));
    ASSERT_EQ(manifest["frames"].size(), 9u);
    int rendered = 0;
    for (const auto& frame : manifest["frames"])
        if (!frame["gi"].get<std::string>().empty()) ++rendered;
    // The two ends and at least the first middle, and not every frame.
    EXPECT_GE(rendered, 3);
    EXPECT_LT(rendered, 9) << "nothing skipped on a day whose light hardly changes";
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
    const RunResult imported = run_cli("import " + quoted(bake) + " -o " + quoted(pack) +
                                       " --report " + quoted(dir / "report"));
    ASSERT_EQ(imported.exit_code, 0) << imported.output;
    EXPECT_NE(imported.output.find(std::to_string(9 - rendered) +
                                   " sunlit frames were not rendered (an adaptive bake)"),
              std::string::npos)
        << imported.output;
    const Pack p = read_pack(pack);
    EXPECT_EQ(p.sun.size(), 9u);
    EXPECT_LE(p.keyframes(), rendered);
    // The bake's record of its decisions, and the import report shows its picture.
    const auto record = nlohmann::json::parse(read_text(bake / "adaptive.json"));
    EXPECT_EQ(record["rendered"].size(), std::size_t(rendered));
    EXPECT_EQ(record["intervals"][0]["middle"], 4);
    EXPECT_NE(read_text(dir / "report" / "index.html").find("<h2>The adaptive bake</h2>"),
              std::string::npos);
    EXPECT_EQ(read_text(dir / "report" / "adaptive_bake.svg"), read_text(bake / "adaptive.svg"));
}

}  // namespace
}  // namespace sunlapse
