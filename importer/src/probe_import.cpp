#include "sunlapse/probe_import.h"

#include <algorithm>
#include <cmath>

#include "sunlapse/error.h"

namespace sunlapse {

namespace fs = std::filesystem;

namespace {

Image read_strip(const Bake& bake, const ProbeGrid& grid, const std::string& relative,
                 const std::string& what) {
    const std::string where = (bake.dir / "manifest.json").string() + ": " + what + ": ";
    if (relative.empty())
        throw Error(where +
                    "no probe file named, though the manifest has a probe grid "
                    "(bake again to render the probes)");
    const fs::path path = bake.dir / relative;
    // The header only: the pixels are decoded once, below, and checked there.
    const std::string problem =
        check_exr(path, grid.strip_width(), grid.strip_height(), /*read_pixels=*/false);
    if (!problem.empty()) throw Error(where + relative + ": " + problem);
    Image strip = read_image(path);
    for (float v : strip.pixels)
        if (!std::isfinite(v)) throw Error(where + relative + ": non-finite pixels");
    return strip;
}

}  // namespace

Image probe_sh(const Image& strip, const ProbeGrid& grid) {
    Image out(kProbeShCoefficients, grid.count(), 3);
    for (int p = 0; p < grid.count(); ++p) {
        const ShCoefficients c = fit_probe_tile(strip, p, grid.tile_width, grid.tile_height);
        for (int i = 0; i < kProbeShCoefficients; ++i)
            for (int ch = 0; ch < 3; ++ch) out.at(i, p, ch) = c[std::size_t(i)][ch];
    }
    return out;
}

std::optional<ProbeDay> read_probe_day(const Bake& bake) {
    const Manifest& m = bake.manifest;
    if (!m.probes) return std::nullopt;
    ProbeDay day;
    day.grid = *m.probes;
    day.indirect.resize(m.frames.size());
    for (std::size_t t = 0; t < m.frames.size(); ++t) {
        if (!bake.rendered[t]) continue;
        const ManifestFrame& f = m.frames[t];
        day.indirect[t] =
            probe_sh(read_strip(bake, day.grid, f.probe_indirect, frame_label(f)), day.grid);
    }
    day.sky = probe_sh(read_strip(bake, day.grid, m.probe_sky, "probe_sky"), day.grid);
    return day;
}

PackProbes compress_probes(const ProbeDay& day, const std::vector<int>& keys,
                           const StreamingOptions& streaming) {
    PackProbes out;
    out.origin = glm::vec3(day.grid.origin);
    out.spacing_m = glm::vec3(day.grid.spacing_m);
    out.counts = day.grid.counts;
    out.sky = day.sky;
    const int T = int(keys.size());
    if (T == 0) return out;
    std::vector<const Image*> columns;
    for (int t : keys) columns.push_back(&day.indirect[std::size_t(t)]);
    const std::size_t rows = columns.front()->pixels.size();
    const TemporalSpectrum spectrum =
        temporal_spectrum(rows, T, image_columns(columns), /*centre=*/false, streaming);
    const int K = std::clamp(spectrum.components_for(kProbeVarianceCaptured), 1, T);
    const TemporalBasis basis = temporal_basis(spectrum, K, image_columns(columns), streaming);
    UnitPeakBasis stored = unit_peak_basis(basis, kProbeShCoefficients, day.grid.count());
    out.basis = std::move(stored.images);
    out.coefficients = std::move(stored.coefficients);
    return out;
}

}  // namespace sunlapse
