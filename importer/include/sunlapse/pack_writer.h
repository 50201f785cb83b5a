// Writing packs (the format is documented in runtime/include/sunlapse/pack.h,
// pack_layout.h and docs/pack.md; read_pack() is its reader).
#pragma once

#include <filesystem>

#include "sunlapse/pack.h"

namespace sunlapse {

// Validates `pack` (validate_pack) and writes it as a multi-part half-float
// EXR, atomically (temporary + rename). Values beyond half's range are clamped
// to +-65504 so no pixel becomes infinite.
void write_pack(const std::filesystem::path& path, const Pack& pack);

// The pack exactly as read_pack() will return it after write_pack(): every
// image rounded to half (clamped as above); coefficients and header floats are
// stored as 32-bit floats and unchanged. The closed loop judges this.
Pack as_stored(const Pack& pack);

}  // namespace sunlapse
