#include "sunlapse/pack_writer.h"

#include <algorithm>

#include "sunlapse/pack_coding.h"
#include "sunlapse/pack_layout.h"

namespace sunlapse {

namespace {

// The largest finite half float.
constexpr float kHalfMax = 65504.0f;

// As the file stores it, in place: clamped to half's finite range, rounded to
// half, and every zero +0 (the sign of a zero changes no sum, and -0, a
// negative value rounded to nothing, is a different half to ZIP: 7 % of the
// demo day's quantised pack as version 1 stored it).
void store_as_half(Image& image) {
    for (float& v : image.pixels) {
        v = half_rounded(std::clamp(v, -kHalfMax, kHalfMax));
        if (v == 0.0f) v = 0.0f;
    }
}

}  // namespace

Pack as_stored(const Pack& pack) {
    Pack out = pack;
    for (Image& b : out.basis) store_as_half(b);
    if (out.mean) store_as_half(*out.mean);
    store_as_half(out.sky);
    if (out.sky_environment) store_as_half(*out.sky_environment);
    if (out.probes) {
        for (Image& b : out.probes->basis) store_as_half(b);
        store_as_half(out.probes->sky);
    }
    return out;
}

void write_pack(const std::filesystem::path& path, const Pack& pack,
                const PackLayoutOptions& options) {
    validate_pack(pack, path.string());
    ExrAttributes a;
    a[pack_attribute::kFormatVersion] = kPackFormatVersion;  // the layout written here
    a[pack_attribute::kMode] = pack.mode;
    a[pack_attribute::kCamera] = pack.camera;
    a[pack_attribute::kScene] = pack.scene;
    a[pack_attribute::kSceneHash] = pack.scene_hash;
    a[pack_attribute::kWidth] = pack.width;
    a[pack_attribute::kHeight] = pack.height;
    a[pack_attribute::kComponents] = pack.components();
    a[pack_attribute::kKeyframeCount] = pack.keyframes();
    a[pack_attribute::kHasMean] = pack.mean ? 1 : 0;
    a[pack_attribute::kKeyframeMinutes] =
        std::vector<float>(pack.keyframe_minutes.begin(), pack.keyframe_minutes.end());
    a[pack_attribute::kCoefficients] = pack.coefficients;
    a[pack_attribute::kVariance] = pack.variance;
    std::vector<float> minutes, direction, irradiance, sky_scale;
    for (const PackSunSample& s : pack.sun) {
        minutes.push_back(float(s.minute));
        for (int c = 0; c < 3; ++c) {
            direction.push_back(s.direction[c]);
            irradiance.push_back(s.irradiance[c]);
        }
        sky_scale.push_back(s.sky_scale);
    }
    a[pack_attribute::kSunMinutes] = minutes;
    a[pack_attribute::kSunDirection] = direction;
    a[pack_attribute::kSunIrradiance] = irradiance;
    a[pack_attribute::kSunSkyScale] = sky_scale;
    if (const auto& probes = pack.probes) {
        a[pack_attribute::kProbeComponents] = probes->components();
        a[pack_attribute::kProbeShOrder] = probes->sh_order;
        a[pack_attribute::kProbeOrigin] =
            std::vector<float>{probes->origin.x, probes->origin.y, probes->origin.z};
        a[pack_attribute::kProbeSpacing] =
            std::vector<float>{probes->spacing_m.x, probes->spacing_m.y, probes->spacing_m.z};
        a[pack_attribute::kProbeCounts] = std::vector<float>{
            float(probes->counts[0]), float(probes->counts[1]), float(probes->counts[2])};
        a[pack_attribute::kProbeCoefficients] = probes->coefficients;
    }

    // Rounded here already so the file holds exactly as_stored()'s values
    // (the door's float-to-half conversion would round the same way).
    const Pack stored = as_stored(pack);
    std::vector<ExrPart> parts;
    for (int k = 0; k < stored.components(); ++k)
        parts.push_back({basis_part_name(k), stored.basis[k]});
    if (stored.mean) parts.push_back({kMeanPartName, *stored.mean});
    parts.push_back({kSkyPartName, stored.sky});
    if (stored.sky_environment) parts.push_back({kSkyEnvironmentPartName, *stored.sky_environment});
    if (stored.probes) {
        for (int k = 0; k < stored.probes->components(); ++k)
            parts.push_back({probe_basis_part_name(k), stored.probes->basis[std::size_t(k)]});
        parts.push_back({kProbeSkyPartName, stored.probes->sky});
    }
    // Quantised parts (whole multiples of one step) as their integers,
    // colour-predicted (sunlapse/pack_coding.h): lossless, a third smaller on
    // the demo day's quantised basis.
    if (options.integer_coding)
        for (ExrPart& part : parts)
            if (std::optional<IntegerCodedImage> coded = integer_coded(part.image)) {
                part.image = std::move(coded->stored);
                a[integer_coding_attribute(part.name)] = std::move(coded->coding);
            }
    // The header once (read_pack() reads the first part's): repeated on every
    // part it was a fifth of the demo day's pack. ZIP at zlib's level 9: ~10 %
    // smaller than OpenEXR's default on quantised bases, lossless either way;
    // each part one tile, so one ZIP stream (3-4 % smaller than 16-row blocks).
    ExrPartsLayout layout;
    layout.type = ExrPixelType::Half;
    layout.attributes_on_first_part_only = true;
    layout.zip_level = 9;
    layout.single_tile = options.single_tile;
    write_exr_parts(path, parts, a, layout);
}

}  // namespace sunlapse
