// Keyframes: the bisection itself (with a known answer), and through the
// importer with the real metric: a sequence linear in time needs exactly its
// two ends, a kink needs a keyframe at it, night needs none.
#include <gtest/gtest.h>

#include <algorithm>
#include <string>

#include "sunlapse/import.h"
#include "sunlapse/keyframes.h"
#include "synthetic_bake.h"
#include "test_support.h"

namespace sunlapse {
namespace {

// An interval is acceptable when it does not straddle any of `kinks`.
KeyframeSelector selector_with_kinks(std::vector<int> kinks, int* calls = nullptr) {
    return KeyframeSelector{[kinks, calls](int a, int b) {
        if (calls) ++*calls;
        for (int k : kinks)
            if (a < k && k < b) return false;
        return true;
    }};
}

TEST(KeyframeSelector, StraightRunNeedsOnlyItsEnds) {
    EXPECT_EQ(selector_with_kinks({}).select(std::vector<bool>(30, true)),
              (std::vector<int>{0, 29}));
}

TEST(KeyframeSelector, EveryKinkBecomesAKeyframe) {
    const std::vector<int> keys = selector_with_kinks({7, 22}).select(std::vector<bool>(30, true));
    EXPECT_TRUE(std::is_sorted(keys.begin(), keys.end()));
    EXPECT_NE(std::find(keys.begin(), keys.end(), 7), keys.end());
    EXPECT_NE(std::find(keys.begin(), keys.end(), 22), keys.end());
    EXPECT_LT(keys.size(), 12u);  // bisection, not every frame
}

TEST(KeyframeSelector, NightCollapsesAndRunsAreSeparate) {
    std::vector<bool> usable(20, false);
    EXPECT_TRUE(selector_with_kinks({}).select(usable).empty());
    EXPECT_TRUE(all_keyframes(usable).empty());
    for (int i = 5; i <= 14; ++i) usable[i] = true;
    EXPECT_EQ(selector_with_kinks({}).select(usable), (std::vector<int>{5, 14}));
    usable[10] = false;  // two runs: 5..9 and 11..14
    EXPECT_EQ(selector_with_kinks({}).select(usable), (std::vector<int>{5, 9, 11, 14}));
    usable.assign(20, false);
    usable[3] = true;  // a single usable frame is its own keyframe
    EXPECT_EQ(selector_with_kinks({}).select(usable), (std::vector<int>{3}));
}

TEST(AdaptiveBake, RendersOnlyWhatTheBisectionAsks) {
    std::vector<int> rendered_order;
    int render_calls = 0;
    const auto render = [&](const std::vector<int>& frames) {
        ++render_calls;
        rendered_order.insert(rendered_order.end(), frames.begin(), frames.end());
    };
    // Linear day: the ends and one middle frame.
    const auto linear =
        adaptive_bake(std::vector<bool>(33, true), render, [](int, int, int) { return true; });
    EXPECT_EQ(linear, (std::vector<int>{0, 16, 32}));
    EXPECT_EQ(render_calls, 2);
    // A middle frame judged visible forces the split, level by level.
    render_calls = 0;
    const auto split = adaptive_bake(std::vector<bool>(33, true), render,
                                     [](int a, int, int b) { return !(a == 0 && b == 32); });
    EXPECT_EQ(split, (std::vector<int>{0, 8, 16, 24, 32}));
    EXPECT_EQ(render_calls, 3);
    // Night renders nothing.
    render_calls = 0;
    EXPECT_TRUE(adaptive_bake(std::vector<bool>(10, false), render, [](int, int, int) {
                    return true;
                }).empty());
    EXPECT_EQ(render_calls, 0);
}

TEST(AdaptiveBake, AHalfTheHalfTestAcceptsIsNotSplit) {
    std::vector<int> rendered;
    std::vector<std::string> asked;
    const auto render = [&](const std::vector<int>& frames) {
        rendered.insert(rendered.end(), frames.begin(), frames.end());
    };
    // Every middle fails; the half test accepts only the first half of
    // [0, 32], so its middle (8) and everything under it is never rendered,
    // while the second half is bisected down to adjacent frames.
    const auto frames = adaptive_bake(
        std::vector<bool>(33, true), render, [](int, int, int) { return false; },
        [&](int a, int mid, int b, Half h) {
            asked.push_back(std::to_string(a) + "," + std::to_string(mid) + "," +
                            std::to_string(b) + (h == Half::First ? " first" : " second"));
            return a == 0 && b == 32 && h == Half::First;
        });
    std::vector<int> expected{0};
    for (int t = 16; t <= 32; ++t) expected.push_back(t);
    EXPECT_EQ(frames, expected);
    EXPECT_EQ(std::find(rendered.begin(), rendered.end(), 8), rendered.end());
    // Asked right after its interval failed: [0, 32]'s two halves first.
    ASSERT_GE(asked.size(), 2u);
    EXPECT_EQ(asked[0], "0,16,32 first");
    EXPECT_EQ(asked[1], "0,16,32 second");
    // Halves of two steps are asked about ([16, 18] of [16, 20]); a half of
    // one step ([30, 31] of [30, 32]) is not.
    EXPECT_NE(std::find(asked.begin(), asked.end(), "16,18,20 first"), asked.end());
    EXPECT_EQ(std::find(asked.begin(), asked.end(), "30,31,32 first"), asked.end());
}

TEST(Keyframes, TheFewestFramesAreALinearDaysEndsAndABentDaysKink) {
    const auto any = [](int, int) { return true; };
    // A linear day: its two ends, or as few as the longest gap allows.
    EXPECT_EQ(fewest_frames(std::vector<bool>(33, true), any, 40), (std::vector<int>{0, 32}));
    EXPECT_EQ(fewest_frames(std::vector<bool>(33, true), any, 8),
              (std::vector<int>{0, 8, 16, 24, 32}));
    // A kink at frame 13: no gap may cross it, so it is rendered, and only it.
    const auto kinked = [](int a, int b) { return !(a < 13 && 13 < b); };
    EXPECT_EQ(fewest_frames(std::vector<bool>(21, true), kinked, 40),
              (std::vector<int>{0, 13, 20}));
    // Each run of sunlit frames on its own; the night renders nothing.
    std::vector<bool> usable(12, true);
    for (int t : {0, 5, 6, 11}) usable[std::size_t(t)] = false;
    EXPECT_EQ(fewest_frames(usable, any, 40), (std::vector<int>{1, 4, 7, 10}));
    EXPECT_TRUE(fewest_frames(std::vector<bool>(5, false), any, 40).empty());
}

TEST(Keyframes, AMiddleVerifiedBakeRendersEachSpansMiddleToo) {
    const auto any = [](int, int) { return true; };
    const auto always = [](int, int, int) { return true; };
    // A linear day: one span, judged by its middle.
    EXPECT_EQ(fewest_middle_verified_frames(std::vector<bool>(33, true), any, always, 16),
              (std::vector<int>{0, 16, 32}));
    // Middles that pass only over 4 steps: every other frame.
    const auto short_spans = [](int a, int, int b) { return b - a <= 4; };
    EXPECT_EQ(fewest_middle_verified_frames(std::vector<bool>(17, true), any, short_spans, 16),
              (std::vector<int>{0, 2, 4, 6, 8, 10, 12, 14, 16}));
    // Halves may not cross a kink: it is rendered, as an end or a middle.
    const auto kinked = [](int a, int b) { return !(a < 13 && 13 < b); };
    const std::vector<int> bent =
        fewest_middle_verified_frames(std::vector<bool>(21, true), kinked, always, 16);
    EXPECT_NE(std::find(bent.begin(), bent.end(), 13), bent.end());
    // Two spans, 13 ending one or in the middle of one (0 3 6 13 20): five frames,
    // where gaps alone needed three.
    EXPECT_EQ(bent.size(), 5u);
    // An odd span may be judged at either middle: only the later passes here.
    const auto later = [](int a, int m, int b) { return a == 0 && m == 2 && b == 3; };
    EXPECT_EQ(fewest_middle_verified_frames(std::vector<bool>(4, true), any, later, 16),
              (std::vector<int>{0, 2, 3}));
    // Nothing passes: every frame.
    EXPECT_EQ(fewest_middle_verified_frames(std::vector<bool>(5, true), any,
                                            [](int, int, int) { return false; }, 16),
              (std::vector<int>{0, 1, 2, 3, 4}));
}

// Through the importer, with the perceptual metric judging tone-mapped composites.
ImportResult import_day(const test::SyntheticDay& day, KeyframeMode mode = KeyframeMode::Adaptive) {
    const auto dir = test::scratch_dir() / "bake";
    test::write_synthetic_bake(dir, day);
    ImportOptions options;
    options.keyframes = mode;
    options.quality = QualityMode::None;  // the keyframes alone
    options.components = 2;
    return import_bake(dir, options);
}

TEST(Keyframes, LinearInTimeNeedsExactlyItsTwoEnds) {
    test::SyntheticDay day;
    day.minutes = test::minutes_from(480, 15, 21);
    day.indirect = test::low_rank_indirect(
        day.width, day.height,
        {[](int f) { return 0.05f + 0.04f * f; }, [](int f) { return 0.5f - 0.02f * f; }});
    const ImportResult r = import_day(day);
    EXPECT_EQ(r.pack.keyframe_minutes, (std::vector<int>{480, 780}));
    // The same day with --keyframes all keeps every frame (the test can tell).
    EXPECT_EQ(import_day(day, KeyframeMode::All).pack.keyframes(), 21);
}

TEST(Keyframes, AKinkNeedsAKeyframeAtIt) {
    test::SyntheticDay day;
    day.minutes = test::minutes_from(480, 15, 21);
    // Indirect light rises until frame 13 (minute 675), then falls steeply.
    day.indirect = test::low_rank_indirect(
        day.width, day.height,
        {[](int f) { return f <= 13 ? 0.1f + 0.05f * f : 0.75f - 0.15f * (f - 13); }});
    const ImportResult r = import_day(day);
    const auto& keys = r.pack.keyframe_minutes;
    std::string listed;
    for (int m : keys) listed += std::to_string(m) + " ";
    EXPECT_NE(std::find(keys.begin(), keys.end(), 675), keys.end())
        << "keyframes miss the kink: " << listed;
    EXPECT_LT(keys.size(), 21u);
    EXPECT_EQ(keys.front(), 480);
    EXPECT_EQ(keys.back(), 780);
}

TEST(Keyframes, NightCollapsesToNoKeyframes) {
    test::SyntheticDay day;
    day.minutes = test::minutes_from(0, 60, 6);
    day.sun_up = std::vector<bool>(6, false);
    day.indirect = [&](int) { return Image(day.width, day.height, 3, 0.0f); };
    const ImportResult r = import_day(day);
    EXPECT_EQ(r.pack.keyframes(), 0);
    EXPECT_EQ(r.pack.components(), 0);
    EXPECT_EQ(r.pack.sun.size(), 6u);

    // Night at both ends of a day: keyframes only where the sun is up.
    test::SyntheticDay dawn_to_dusk = day;
    dawn_to_dusk.minutes = test::minutes_from(240, 30, 16);
    dawn_to_dusk.sun_up = std::vector<bool>(16, true);
    for (int f : {0, 1, 2, 14, 15}) dawn_to_dusk.sun_up[f] = false;
    dawn_to_dusk.indirect = [&](int f) {
        const bool up = f >= 3 && f <= 13;
        return Image(day.width, day.height, 3, up ? 0.2f : 0.0f);
    };
    const ImportResult d = import_day(dawn_to_dusk);
    ASSERT_FALSE(d.pack.keyframe_minutes.empty());
    EXPECT_EQ(d.pack.keyframe_minutes.front(), 240 + 3 * 30);
    EXPECT_EQ(d.pack.keyframe_minutes.back(), 240 + 13 * 30);
}

}  // namespace
}  // namespace sunlapse
