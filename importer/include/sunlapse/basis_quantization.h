// Quantised storage of a pack's basis images (docs/pack.md "Quantised basis").
//
// A basis image at k >= ~5 is mostly the day's residual Monte Carlo noise,
// which ZIP cannot shrink: stored exactly in half it costs nearly its raw
// 2 bytes a value. What a viewer sees of component k at keyframe t is
// c_k(t) B_k, so a rounding step on B_k matters in proportion to c_k(t).
// Rounding every component to a step that gives its term the SAME mean
// square change over the day's keyframes (the rate-optimal allocation for a
// bound on the day's mean squared error) leaves few distinct values in the
// noisy components, which ZIP then packs. (Equal LARGEST changes, step_k =
// change / max_t |c_k(t)|, the allocation for a worst-case bound, was
// measured too: on the demo day its pack is 9 % larger, docs/import.md.)
//
// The result is an ordinary version-1 pack: read_pack() and the runtime read
// it unchanged. The closed loop judges it as stored (import.cpp), so how
// coarse the step may be is decided by the perceptual metric, not here.
#pragma once

#include "sunlapse/pack.h"

namespace sunlapse {

// Every integer of magnitude up to 2^11 is a half exactly (11 significant bits).
inline constexpr int kHalfExactIntegers = 2048;

struct BasisQuantization {
    Pack pack;
    int quantized_components = 0;  // the others are stored as they were
};

// Component k's values rounded to whole multiples of
//     step_k = change / rms_t c_k(t)       (c_k(t): the pack's coefficients, keyframes)
// so the component's term c_k(t) B_k(p) moves by at most
// change / 2 x |c_k(t)| / rms_t c_k(t) at keyframe t, per pixel and channel
// in the pack's linear units, and by at most change / 2 in the root mean
// square over the keyframes (between keyframes the weights interpolate theirs).
// Stored as n / 2048 for the integer n = round(B_k / step_k): exact in half
// while |n| <= 2048, so as_stored() changes nothing more and the image keeps
// |values| <= 1; coefficient c_k(t) becomes c_k(t) step_k 2048, so the term is
// c_k(t) step_k n. A component whose step would be finer than its peak / 2048
// (the integers' finest), or whose coefficients are all 0, stays as it was
// (half's own rounding). change <= 0: the pack unchanged.
//
// Diffused: each value's rounding error is carried on to its unvisited
// neighbours (Floyd-Steinberg, per channel), so the error of a component's
// term averages out over a few pixels: what the eye and the judge's blur
// see is local means. A term's change per value is then up to ~2x nearest's,
// not change / 2; the closed loop judges it as it is stored either way.
enum class BasisRounding { Nearest, Diffused };
BasisQuantization quantized_basis(const Pack& pack, double change,
                                  BasisRounding rounding = BasisRounding::Nearest);

// The pack's sky image (RGB at scale 1, times s(t) at run time) with every
// value rounded to the nearest whole multiple of `step`, a power of two:
// n x step is exact in half while |n| <= 2048 (the reader is unchanged;
// larger values keep half's own, coarser rounding). The sky holds the bake's
// Monte Carlo noise in its low bits, which ZIP cannot shrink; how coarse the
// step may be, the importer's judge decides (import.cpp, docs/pack.md
// "Quantised sky"). step <= 0 or not a power of two: refused (Error).
Image quantized_sky(const Image& sky, double step);

}  // namespace sunlapse
