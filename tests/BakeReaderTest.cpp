// read_bake()'s progress hooks: the manifest's frame count comes before any
// image is read, so the importer's bar needs no second parse of the manifest.
#include <gtest/gtest.h>

#include <algorithm>
#include <vector>

#include "sunlapse/bake_reader.h"
#include "synthetic_bake.h"
#include "test_support.h"

namespace sunlapse {
namespace {

TEST(BakeReader, SaysTheFrameCountBeforeReadingAFrame) {
    const std::filesystem::path dir = test::scratch_dir() / "bake";
    const test::SyntheticDay day = test::rank2_noisy_day(
        /*frames=*/6, /*step_minutes=*/15, /*swing_per_frame=*/0.2f, /*sigma=*/0.03f, /*seed=*/3,
        /*write_noise=*/false);
    test::write_synthetic_bake(dir, day);
    std::vector<int> calls;  // the frame count, then -1 per frame read
    BakeReadOptions options;
    options.on_manifest = [&](int frames) { calls.push_back(frames); };
    const Bake bake = read_bake(dir, options, [&](int) { calls.push_back(-1); });
    const int frames = int(bake.manifest.frames.size());
    ASSERT_EQ(frames, 6);
    ASSERT_FALSE(calls.empty());
    EXPECT_EQ(calls.front(), frames);
    EXPECT_EQ(std::count(calls.begin(), calls.end(), -1), frames);
    EXPECT_EQ(std::count(calls.begin(), calls.end(), frames), 1);
}

}  // namespace
}  // namespace sunlapse
