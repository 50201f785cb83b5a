// Keyframes: the paper's recursive bisection of the day (§3.2), and the
// on-demand bake that the bisection is for.
//
// Frames are source frame indices in time order. An interval [first, last] is
// accepted when the test says the frames inside it are invisible when linearly
// interpolated from its two ends; otherwise it is split at its middle frame and
// both halves are tried. Intervals of adjacent frames are always accepted. The
// keyframes are the ends of the accepted intervals. Night frames (sun down, or
// not rendered) get no keyframes: each maximal run of usable frames is bisected
// on its own, so a whole night collapses to none.
#pragma once

#include <functional>
#include <vector>

namespace sunlapse {

// True when every frame strictly inside [first, last] is invisible when
// interpolated from first and last (the importer judges EVERY frame inside).
using IntervalTest = std::function<bool(int first, int last)>;

struct KeyframeSelector {
    IntervalTest acceptable;

    // Adaptive keyframes over the usable frames (`usable[i]`: sun up and rendered).
    std::vector<int> select(const std::vector<bool>& usable) const;
    // Bisection of one run [first, last]; both ends are keyframes.
    std::vector<int> bisect(int first, int last) const;
};

// `--keyframes all`: every usable frame.
std::vector<int> all_keyframes(const std::vector<bool>& usable);

// `bake --adaptive`: render only what the bisection asks for. Renders each
// run's two ends, then, level by level, the middle frame of every interval
// still open (one render call per level, so the renderer can run them in
// parallel), and accepts an interval when its middle frame is invisible when
// interpolated from its ends (the frames not rendered cannot be judged).
//   render(frames)               renders those frames (blocking)
//   middle_ok(first, mid, last)  judges the rendered middle frame
//   half_ok(first, mid, last, h) asked when middle_ok(first, mid, last) has
//                                just said no, for each half h longer than
//                                one step: whether that half can be accepted
//                                without rendering its own middle, from the
//                                three frames rendered (unset: never; each
//                                half is split as the bisection does)
// Returns the rendered frames, in time order.
enum class Half { First, Second };  // [first, mid] or [mid, last]
using RenderFrames = std::function<void(const std::vector<int>& frames)>;
using MiddleTest = std::function<bool(int first, int middle, int last)>;
using HalfTest = std::function<bool(int first, int middle, int last, Half half)>;
std::vector<int> adaptive_bake(const std::vector<bool>& sun_up, const RenderFrames& render,
                               const MiddleTest& middle_ok, const HalfTest& half_ok = {});

// How far an on-demand bake could go, found with the whole day at hand
// (bench_adaptive --bounds, docs/adaptive.md "How far the bisection is from the
// best"). Both are dynamic programs over each run of usable frames; gaps
// between rendered frames are at most max_gap steps.
//
// fewest_frames: the fewest frames a bake could render so that every frame
// it skips passes when interpolated from its rendered neighbours
// (`all_inside_pass(a, b)`: every frame strictly inside [a, b] passes from a
// and b). No bake, however it chooses, renders fewer and skips nothing
// visible.
std::vector<int> fewest_frames(const std::vector<bool>& usable, const IntervalTest& all_inside_pass,
                               int max_gap);
// fewest_middle_verified_frames: the same, for a bake that, as `adaptive_bake`
// does, accepts nothing it has not judged: the rendered frames are a chain of
// adjacent pairs and of spans [a, b] whose middle m (either middle when b - a
// is odd) is rendered and passes `middle_ok(a, m, b)`, each half passing
// `all_inside_pass`. What a bisection could reach if it knew where to split.
std::vector<int> fewest_middle_verified_frames(const std::vector<bool>& usable,
                                               const IntervalTest& all_inside_pass,
                                               const MiddleTest& middle_ok, int max_gap);

// The runs of consecutive usable frames, as [first, last] pairs.
std::vector<std::pair<int, int>> usable_runs(const std::vector<bool>& usable);

}  // namespace sunlapse
