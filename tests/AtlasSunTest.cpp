// The sun table of an atlas pack (importer/include/sunlapse/atlas_import.h):
// the sun every kSunTableStepMinutes from the manifest's location and date,
// so that a free camera at a minute between frames gets that minute's sun
// and not a lerp of the frames' (pure: no renderer).
#include <gtest/gtest.h>

#include <glm/geometric.hpp>

#include "sunlapse/atlas_import.h"
#include "sunlapse/sun.h"
#include "sunlapse/weights.h"

namespace sunlapse {
namespace {

// Kolding on the solstice, frames at 10:00 and 12:00, as plan writes them.
Manifest two_frame_manifest() {
    Manifest m;
    m.location.latitude_deg = 55.49;
    m.location.longitude_deg = 9.47;
    m.location.utc_offset_hours = 2;
    m.date = "2026-06-21";
    for (int minute : {600, 720}) {
        const SunPosition sun = sun_position(m.location, 2026, 6, 21, minute);
        ManifestFrame f;
        f.index = int(m.frames.size());
        f.minute = minute;
        f.sun_direction = sun.direction;
        f.sun_irradiance = direct_normal_irradiance_w_m2(sun.elevation_deg);
        f.sky_scale = sky_scale(sun.elevation_deg);
        m.frames.push_back(f);
    }
    return m;
}

std::vector<PackSunSample> frame_suns(const Manifest& m) {
    std::vector<PackSunSample> suns;
    for (const ManifestFrame& f : m.frames)
        suns.push_back({f.minute, glm::vec3(glm::normalize(f.sun_direction)),
                        glm::vec3(f.sun_irradiance), float(f.sky_scale)});
    return suns;
}

TEST(AtlasSun, TheTableHoldsTheSunEveryFiveMinutesBetweenTheFrames) {
    const Manifest m = two_frame_manifest();
    const std::vector<PackSunSample> frames = frame_suns(m);
    Pack pack;
    pack.sun = exact_sun_table(m, frames);
    // 10:00, 10:05, ..., 12:00.
    ASSERT_EQ(pack.sun.size(), std::size_t((720 - 600) / kSunTableStepMinutes + 1));
    EXPECT_EQ(pack.sun.front().minute, 600);
    EXPECT_EQ(pack.sun.back().minute, 720);
    // At the frames: the frames' own sun.
    EXPECT_LT(glm::length(pack.sun.front().direction - frames.front().direction), 1e-6f);
    EXPECT_LT(glm::length(pack.sun.back().irradiance - frames.back().irradiance), 1e-3f);

    // At 11:00 the runtime's sun (sun_at) is the sun at 11:00, where the
    // lerp of the two frames was off by far more.
    const SunPosition at_11 = sun_position(m.location, 2026, 6, 21, 660);
    const glm::vec3 truth(at_11.direction);
    const glm::vec3 truth_irradiance(direct_normal_irradiance_w_m2(at_11.elevation_deg));
    const PackSunSample exact = sun_at(pack, 660);
    EXPECT_LT(glm::length(exact.direction - truth), 1e-5f);
    EXPECT_LT(glm::length(exact.irradiance - truth_irradiance), 1e-3f * truth_irradiance.x);
    Pack lerped;
    lerped.sun = frames;
    const PackSunSample old = sun_at(lerped, 660);
    // The chord of two hours of the sun's arc: 0.0128 rad (0.73 degrees)
    // measured, enough to move a wall's cos(theta) by a few per cent.
    EXPECT_GT(glm::length(old.direction - truth), 5e-3f);
    // Between two table rows the lerp is 5 minutes long: a chord under 1e-4.
    EXPECT_LT(glm::length(sun_at(pack, 662.5).direction -
                          glm::vec3(sun_position(m.location, 2026, 6, 21, 662.5).direction)),
              1e-4f);
}

TEST(AtlasSun, FramesThatAreNotThePlannedSunAreKeptAsTheyAre) {
    Manifest m = two_frame_manifest();
    std::vector<PackSunSample> frames = frame_suns(m);
    frames[1].direction = glm::vec3(0, 1, 0);  // a hand-made bake's overhead sun
    const std::vector<PackSunSample> kept = exact_sun_table(m, frames);
    ASSERT_EQ(kept.size(), frames.size());
    EXPECT_EQ(kept[1].direction, glm::vec3(0, 1, 0));
    for (const char* date : {"", "2026-13-01", "21/06/2026"}) {  // no date to compute the sun from
        m.date = date;
        EXPECT_EQ(exact_sun_table(m, frame_suns(m)).size(), 2u) << date;
    }
}

}  // namespace
}  // namespace sunlapse
