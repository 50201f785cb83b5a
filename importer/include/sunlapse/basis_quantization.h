// Quantised storage of a pack's basis images (docs/pack.md "Quantised basis").
//
// A basis image at k >= ~5 is mostly the day's residual Monte Carlo noise,
// which ZIP cannot shrink: stored exactly in half it costs nearly its raw
// 2 bytes a value. What a viewer sees of component k at a keyframe is
// c_k(t) B_k, so a rounding step on B_k matters in proportion to the largest
// |c_k(t)|. Rounding every component to a step that gives the SAME largest
// change of the light (the rate-optimal allocation for a bound on the sum)
// leaves few distinct values in the noisy components, which ZIP then packs.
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
//     step_k = max_change / max_t |c_k(t)|        (c_k(t): the pack's coefficients)
// so at every keyframe (and so at every minute between two, whose weights are
// convex combinations of theirs) the component's term c_k(t) B_k(p) moves by at
// most max_change / 2 per pixel and channel, in the pack's linear units.
// Stored as n / 2048 for the integer n = round(B_k / step_k): exact in half
// while |n| <= 2048, so as_stored() changes nothing more and the image keeps
// |values| <= 1; coefficient c_k(t) becomes c_k(t) step_k 2048, so the term is
// c_k(t) step_k n. A component whose step would be finer than its peak / 2048
// (the integers' finest), or whose coefficients are all 0, stays as it was
// (half's own rounding). max_change <= 0: the pack unchanged.
//
// Diffused: each value's rounding error is carried on to its unvisited
// neighbours (Floyd-Steinberg, per channel), so the error of a component's
// term averages out over a few pixels: what the eye and the judge's blur
// see is local means. A term's change per value is then up to ~max_change,
// not max_change / 2; the closed loop judges it as it is stored either way.
enum class BasisRounding { Nearest, Diffused };
BasisQuantization quantized_basis(const Pack& pack, double max_change,
                                  BasisRounding rounding = BasisRounding::Nearest);

}  // namespace sunlapse
