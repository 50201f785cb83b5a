// `sunlapse import --report DIR`: what the import did, for a person.
//   report.json            per source frame: keyframe, failing pixels, PSNR,
//                          noise rms; per K: variance captured; sizes raw /
//                          pack / ratio; per-stage timings; the closed loop's steps;
//                          the tile-sparse basis's rounds (basis_sparsity)
//   variance.svg           eigenvalue spectrum on a log scale (paper Fig. 5)
//   keyframes_per_hour.svg keyframes in each hour of the day (paper Fig. 6)
//   error.svg              failing pixels and PSNR of every frame over the day
//   worst_frame.png        reference | reconstruction | failure map (red), the worst frame
//   basis_tiles.png        the tile-sparse basis's K_j per tile (grey K_j / K), when applied
//   index.html             all of the above on one page
#pragma once

#include <filesystem>
#include <nlohmann/json.hpp>
#include <string>

#include "sunlapse/import.h"

namespace sunlapse {

nlohmann::json report_json(const ImportReport& report);

// "0.61 % of raw, 99.39 % smaller" (needs pack_bytes and raw_bytes).
std::string summary_ratio(const ImportReport& report);

// Writes every file above (each atomically); creates DIR.
void write_import_report(const std::filesystem::path& dir, const ImportReport& report);

// Makes DIR, or throws Error naming `option` when it cannot be made or
// written into: called before the import runs, so that a report that cannot
// be written stops it before the pack is written.
void make_report_folder(const std::filesystem::path& dir, const std::string& option);

}  // namespace sunlapse
