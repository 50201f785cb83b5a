// Writing packs (the format is documented in runtime/include/sunlapse/pack.h,
// pack_layout.h and docs/pack.md; read_pack() is its reader).
#pragma once

#include <filesystem>

#include "sunlapse/pack.h"

namespace sunlapse {

// How write_pack() lays the parts out; either way read_pack() returns the same
// pack. The defaults are the format's (version 2); both off is version 1's
// layout, which bench_pack_coding measures against.
struct PackLayoutOptions {
    bool integer_coding = true;  // quantised parts as their integers (pack_coding.h)
    bool single_tile = true;     // each part one ZIP stream
};

// Validates `pack` (validate_pack) and writes it as a multi-part half-float
// EXR, atomically (temporary + rename). Values beyond half's range are clamped
// to +-65504 so no pixel becomes infinite.
void write_pack(const std::filesystem::path& path, const Pack& pack,
                const PackLayoutOptions& options = {});

// The pack exactly as read_pack() will return it after write_pack(): every
// image rounded to half (clamped as above); coefficients and header floats are
// stored as 32-bit floats and unchanged. The closed loop judges this.
Pack as_stored(const Pack& pack);

}  // namespace sunlapse
