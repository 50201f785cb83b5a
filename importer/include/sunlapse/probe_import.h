// The importer's probe stage (docs/probes.md): a bake's probe tile strips in,
// the pack's PackProbes out, through the same steps as the images:
//   read     per rendered frame, order-2 SH fitted to every probe's tile of
//            its indirect strip (fit_probe_tile; the bake's indirect pass is
//            GI - direct of the same samples); the sky's strip once
//   pca      TemporalBasis over the SAME keyframes as the images, Kp the
//            fewest components holding kProbeVarianceCaptured of the variance
#pragma once

#include <optional>
#include <vector>

#include "sunlapse/bake_reader.h"
#include "sunlapse/pack.h"
#include "sunlapse/temporal_basis.h"

namespace sunlapse {

// Probe light is a few thousand numbers a frame, so keeping nearly all of its
// variance costs little; what is left (1e-4 of the energy) is the bake's noise.
inline constexpr double kProbeVarianceCaptured = 0.9999;

// One frame's probe SH as an image: x = SH coefficient i (9), y = probe p.
struct ProbeDay {
    ProbeGrid grid;
    std::vector<Image> indirect;  // per manifest frame; empty when not rendered
    Image sky;                    // the sky at scale 1
};

// Reads and fits every probe strip of a bake whose manifest has a grid;
// nullopt without one. Throws Error naming the frame, its minute and the file
// for a missing, unreadable or wrongly sized strip.
std::optional<ProbeDay> read_probe_day(const Bake& bake);

// The SH of one strip, per probe (the negatives policy is the images':
// kept here, clamped after reconstruction).
Image probe_sh(const Image& strip, const ProbeGrid& grid);

// PCA of the keyframes' (manifest frame indices, increasing) indirect SH.
PackProbes compress_probes(const ProbeDay& day, const std::vector<int>& keys,
                           const StreamingOptions& streaming = {});

}  // namespace sunlapse
