// The integer coding of a pack's parts (format version 2; docs/pack.md
// "Integer coding"): lossless, wherever a part's values allow it.
//
// A quantised basis image holds whole multiples n q of one step q (q = 1/2048
// for the basis, a power of two for a quantised sky), so a part may store the
// integers instead, after a colour prediction, as exact half floats, most of
// them in the one range where halves are integers spaced by one, [1024, 2048):
//
//     m(p)  = n(p) sign                       sign: +-1, below
//     G'(p) = m_G(p)                          + o_G
//     R'(p) = m_R(p) - round(a_R m_G(p))      + o_R      a_R, a_B: multiples of 1/16
//     B'(p) = m_B(p) - round(a_B m_G(p))      + o_B      round: half away from zero
//
// There the half's low byte is the integer's low byte, so ZIP's own predictor
// (each byte minus the one before) turns into the integers' horizontal
// difference, and the colour prediction leaves the channels little to say
// beyond the green. A channel spanning at most 1024 values lies in [1024,
// 2048) whole; a wider one (up to 2048: a sky's bright window over its dark
// room) keeps its high end there and the rest below 1024, with the sign that
// puts more of the values in the upper range. The pack's header attribute
// "integer_coding_<part name>" holds [sign q, a_R, a_B, o_R, o_G, o_B]; a part
// without one is stored as is (the values themselves, as every part of a
// version 1 pack).
#pragma once

#include <optional>
#include <string>
#include <vector>

#include "sunlapse/image.h"

namespace sunlapse {

inline constexpr const char* kIntegerCodingPrefix = "integer_coding_";

// The header attribute with a part's coding.
inline std::string integer_coding_attribute(const std::string& part_name) {
    return kIntegerCodingPrefix + part_name;
}

struct IntegerCodedImage {
    Image stored;                // the coded values, integers in [0, 2048)
    std::vector<float> coding;   // [sign q, a_R, a_B, o_R, o_G, o_B]
};

// The coding of an RGB image whose values are all whole multiples of one
// power of two q (the largest such), when each coded channel's integers span
// fewer than 2048 values; std::nullopt otherwise (the part is then stored as is).
std::optional<IntegerCodedImage> integer_coded(const Image& image);

// The image a coded part stands for, exactly. Throws Error starting with
// `where` on a coding vector of the wrong size, a q that is not +-a power of
// two, ratios that are not sixteenths, or a stored value that is not an
// integer in [0, 2048).
Image integer_decoded(const Image& stored, const std::vector<float>& coding,
                      const std::string& where);

}  // namespace sunlapse
