#include "sunlapse/atlas_import.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <glm/geometric.hpp>
#include <set>

#include "sunlapse/error.h"
#include "sunlapse/gltf.h"
#include "sunlapse/sun.h"

namespace sunlapse {

namespace fs = std::filesystem;

fs::path atlas_pack_scene(const fs::path& bake_dir, const Manifest& manifest) {
    const std::string where = (bake_dir / "manifest.json").string();
    if (manifest.atlas_scene.empty())
        throw Error(where +
                    ": atlas_scene: missing (an atlas bake names the scene it baked through, "
                    "with its lightmap UVs; rerun sunlapse bake to write it)");
    const fs::path scene = fs::absolute(bake_dir / manifest.atlas_scene).lexically_normal();
    std::error_code ec;
    if (!fs::is_regular_file(scene, ec))
        throw Error(scene.string() +
                    ": missing: the atlas scene the frames were baked through (manifest "
                    "atlas_scene); rerun sunlapse bake to bake it again");
    const GltfScene gltf = load_gltf(scene, /*geometry=*/true);
    for (const GltfMesh& mesh : gltf.meshes)
        if (mesh.uv1.empty())
            throw Error(scene.string() + ": mesh \"" + mesh.name +
                        "\" has no TEXCOORD_1 (lightmap UVs), so the atlas cannot be drawn on it");
    return scene;
}

namespace {

PackSunSample sun_sample(const Location& where, int year, int month, int day, int minute) {
    const SunPosition sun = sun_position(where, year, month, day, minute);
    PackSunSample s;
    s.minute = minute;
    s.direction = glm::vec3(sun.direction);
    s.irradiance = glm::vec3(direct_normal_irradiance_w_m2(sun.elevation_deg));
    s.sky_scale = float(sky_scale(sun.elevation_deg));
    return s;
}

}  // namespace

std::vector<PackSunSample> exact_sun_table(const Manifest& manifest,
                                           const std::vector<PackSunSample>& frame_suns) {
    int year = 0, month = 0, day = 0;
    if (frame_suns.empty() ||
        std::sscanf(manifest.date.c_str(), "%d-%d-%d", &year, &month, &day) != 3)
        return frame_suns;
    // Only a bake whose frames are the planned sun: the table must agree
    // with them exactly where they are (1e-4: float rounding of the stored
    // direction, 1e-3 relative of the irradiance).
    for (const PackSunSample& f : frame_suns) {
        const PackSunSample s = sun_sample(manifest.location, year, month, day, f.minute);
        const float scale = std::max(1.0f, std::max(f.irradiance.x, f.irradiance.y));
        if (glm::length(s.direction - f.direction) > 1e-4f ||
            glm::length(s.irradiance - f.irradiance) > 1e-3f * scale ||
            std::abs(s.sky_scale - f.sky_scale) > 1e-4f)
            return frame_suns;
    }
    std::set<int> minutes;
    for (const PackSunSample& f : frame_suns) minutes.insert(f.minute);
    const int first = *minutes.begin(), last = *minutes.rbegin();
    for (int m = first; m < last; m += kSunTableStepMinutes) minutes.insert(m);
    std::vector<PackSunSample> table;
    for (int m : minutes) table.push_back(sun_sample(manifest.location, year, month, day, m));
    return table;
}

}  // namespace sunlapse
