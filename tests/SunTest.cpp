// The sun against an independent reference (PyEphem, committed as
// tests/data/sun_reference.tsv by scripts/make_sun_reference.py), and the
// clear-sky model's shape: monotone in elevation, zero at night, redder low.
#include <gtest/gtest.h>

#include <cmath>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

#include <glm/geometric.hpp>

#include "sunlapse/sun.h"
#include "test_support.h"

namespace sunlapse {
namespace {

struct ReferenceRow {
    Location location;
    int year = 0, month = 0, day = 0;
    std::string date;
    int minute = 0;
    double geometric_elevation_deg = 0, apparent_elevation_deg = 0, azimuth_deg = 0;
};

std::vector<ReferenceRow> read_reference() {
    const auto path = test::source_root() / "tests" / "data" / "sun_reference.tsv";
    std::ifstream in(path);
    EXPECT_TRUE(in) << path;
    std::vector<ReferenceRow> rows;
    std::string line;
    while (std::getline(in, line)) {
        if (line.empty() || line[0] == '#' || line.rfind("latitude", 0) == 0) continue;
        std::istringstream s(line);
        ReferenceRow r;
        s >> r.location.latitude_deg >> r.location.longitude_deg >> r.location.utc_offset_hours >>
            r.date >> r.minute >> r.geometric_elevation_deg >> r.apparent_elevation_deg >>
            r.azimuth_deg;
        EXPECT_TRUE(s) << "unparsable reference line: " << line;
        std::sscanf(r.date.c_str(), "%d-%d-%d", &r.year, &r.month, &r.day);
        rows.push_back(r);
    }
    return rows;
}

double angle_between_deg(const glm::dvec3& a, const glm::dvec3& b) {
    // atan2 of |a x b| and a.b stays accurate for tiny angles, unlike acos.
    const glm::dvec3 c{a.y * b.z - a.z * b.y, a.z * b.x - a.x * b.z, a.x * b.y - a.y * b.x};
    return std::atan2(std::sqrt(c.x * c.x + c.y * c.y + c.z * c.z),
                      a.x * b.x + a.y * b.y + a.z * b.z) *
           180.0 / 3.14159265358979323846;
}

// The accuracy requirement: 0.05 degrees wherever the sun is more
// than 1 degree up (refraction models disagree below that).
constexpr double kToleranceDeg = 0.05;

TEST(Sun, ReferenceCoversBothHemispheresEquatorPolarAndTheYears1950To2100) {
    const auto rows = read_reference();
    ASSERT_GT(rows.size(), 500u);
    bool north = false, south = false, equator = false, arctic = false, antarctic = false;
    int min_year = 9999, max_year = 0;
    for (const auto& r : rows) {
        north |= r.location.latitude_deg > 30;
        south |= r.location.latitude_deg < -30;
        equator |= std::abs(r.location.latitude_deg) < 0.5;
        arctic |= r.location.latitude_deg > 66.6;
        antarctic |= r.location.latitude_deg < -66.6;
        min_year = std::min(min_year, r.year);
        max_year = std::max(max_year, r.year);
    }
    EXPECT_TRUE(north && south && equator && arctic && antarctic);
    EXPECT_LE(min_year, 1950);
    EXPECT_GE(max_year, 2100);
}

TEST(Sun, GeometricPositionMatchesPyEphemWithin005Degrees) {
    int compared = 0;
    double worst_elevation = 0, worst_direction = 0;
    for (const auto& r : read_reference()) {
        if (r.geometric_elevation_deg <= 1.0) continue;
        const SunPosition p = sun_position(r.location, r.year, r.month, r.day, r.minute);
        const double de = std::abs(p.geometric_elevation_deg - r.geometric_elevation_deg);
        // Compare directions, not raw azimuths: near the zenith a tiny offset
        // is a large azimuth difference but the same sun.
        const double dd = angle_between_deg(
            direction_from_elevation_azimuth(p.geometric_elevation_deg, p.azimuth_deg),
            direction_from_elevation_azimuth(r.geometric_elevation_deg, r.azimuth_deg));
        EXPECT_LE(de, kToleranceDeg)
            << r.date << " minute " << r.minute << " lat " << r.location.latitude_deg;
        EXPECT_LE(dd, kToleranceDeg)
            << r.date << " minute " << r.minute << " lat " << r.location.latitude_deg;
        worst_elevation = std::max(worst_elevation, de);
        worst_direction = std::max(worst_direction, dd);
        ++compared;
    }
    EXPECT_GT(compared, 300);
    std::printf(
        "compared %d positions: worst elevation error %.4f deg, worst direction error %.4f deg\n",
        compared, worst_elevation, worst_direction);
}

TEST(Sun, AzimuthMatchesPyEphemAwayFromTheZenith) {
    // Below 80 degrees elevation the azimuth itself is well conditioned.
    for (const auto& r : read_reference()) {
        if (r.geometric_elevation_deg <= 1.0 || r.geometric_elevation_deg > 80) continue;
        const SunPosition p = sun_position(r.location, r.year, r.month, r.day, r.minute);
        double d = std::abs(p.azimuth_deg - r.azimuth_deg);
        d = std::min(d, 360 - d);
        EXPECT_LE(d * std::cos(r.geometric_elevation_deg * 3.14159265358979 / 180), kToleranceDeg)
            << r.date << " minute " << r.minute;
        // The same 0.05 degrees of sky at the highest elevation allowed here,
        // 80 degrees, is 0.05 / cos(80) = 0.29 degrees of azimuth.
        EXPECT_LE(d, 0.3) << r.date << " minute " << r.minute;
    }
}

TEST(Sun, ApparentElevationMatchesPyEphemRefractionWithin005DegreesAbove1Degree) {
    // PyEphem's refraction (1010 hPa, 10 C) is a different formula from
    // NOAA's; above 1 degree they agree to well within the tolerance.
    double worst = 0;
    for (const auto& r : read_reference()) {
        if (r.apparent_elevation_deg <= 1.0) continue;
        const SunPosition p = sun_position(r.location, r.year, r.month, r.day, r.minute);
        const double d = std::abs(p.elevation_deg - r.apparent_elevation_deg);
        EXPECT_LE(d, kToleranceDeg)
            << r.date << " minute " << r.minute << " elevation " << r.apparent_elevation_deg;
        worst = std::max(worst, d);
    }
    std::printf("worst apparent elevation error above 1 deg: %.4f deg\n", worst);
}

TEST(Sun, RefractionIsStandardAndShrinksWithElevation) {
    // Textbook values (Bennett at 1010 hPa, 10 C): 5.3' at 10 degrees, 0.97'
    // at 45 degrees, within 10 %. At the horizon the published fits disagree
    // (Bennett 34.5', NOAA's polynomial 28.9'), so only the range is checked.
    EXPECT_GT(refraction_deg(0.0) * 60, 28.0);
    EXPECT_LT(refraction_deg(0.0) * 60, 35.0);
    EXPECT_NEAR(refraction_deg(10.0) * 60, 5.3, 0.53);
    EXPECT_NEAR(refraction_deg(45.0) * 60, 0.97, 0.1);
    EXPECT_EQ(refraction_deg(89.0), 0.0);
    double previous = refraction_deg(-0.5);
    for (double e = -0.4; e <= 85.0; e += 0.1) {
        const double r = refraction_deg(e);
        EXPECT_LE(r, previous + 1e-12) << e;
        EXPECT_GT(r, 0.0) << e;
        previous = r;
    }
}

TEST(Sun, DirectionIsUnitAndInGltfAxes) {
    // Due east on the horizon is +X, due north is -Z, the zenith is +Y.
    const glm::dvec3 east = direction_from_elevation_azimuth(0, 90);
    const glm::dvec3 north = direction_from_elevation_azimuth(0, 0);
    const glm::dvec3 up = direction_from_elevation_azimuth(90, 123);
    EXPECT_NEAR(east.x, 1, 1e-12);
    EXPECT_NEAR(north.z, -1, 1e-12);
    EXPECT_NEAR(up.y, 1, 1e-12);
    // Kolding at noon in June: the sun stands in the south (+Z), high.
    const Location kolding{55.49, 9.47, 2};
    const SunPosition noon = sun_position(kolding, 2024, 6, 21, 13 * 60 + 22);
    EXPECT_GT(noon.direction.z, 0.4);
    EXPECT_NEAR(glm::length(noon.direction), 1.0, 1e-12);
    EXPECT_NEAR(noon.azimuth_deg, 180, 2);
    // Sydney at noon in January: the sun stands in the north (-Z).
    const SunPosition sydney = sun_position({-33.87, 151.21, 11}, 1975, 1, 15, 13 * 60);
    EXPECT_LT(sydney.direction.z, 0);
}

TEST(Sun, MinutesOutsideTheDayContinueSmoothly) {
    // Minute 1440 of one day is minute 0 of the next.
    const Location l{10, 20, 3};
    const SunPosition a = sun_position(l, 2024, 2, 28, 1440);
    const SunPosition b = sun_position(l, 2024, 2, 29, 0);
    EXPECT_NEAR(a.geometric_elevation_deg, b.geometric_elevation_deg, 1e-9);
    EXPECT_NEAR(a.azimuth_deg, b.azimuth_deg, 1e-9);
}

TEST(Sun, AirMassIsOneAtZenithAndAbout38AtTheHorizon) {
    EXPECT_NEAR(air_mass_kasten_young(90), 1.0, 1e-3);
    EXPECT_NEAR(air_mass_kasten_young(30), 1.995, 0.01);  // ~1/sin(30) with curvature
    EXPECT_NEAR(air_mass_kasten_young(0), 37.9, 0.5);     // Kasten & Young's horizon value
}

TEST(Sun, IrradianceIsZeroBelowTheHorizonAndMonotoneInElevation) {
    EXPECT_EQ(direct_normal_irradiance_w_m2(0.0), glm::dvec3(0.0));
    EXPECT_EQ(direct_normal_irradiance_w_m2(-5.0), glm::dvec3(0.0));
    EXPECT_EQ(direct_normal_irradiance_w_m2(-90.0), glm::dvec3(0.0));
    glm::dvec3 previous(0.0);
    for (double e = 0.05; e <= 90.0; e += 0.05) {
        const glm::dvec3 now = direct_normal_irradiance_w_m2(e);
        for (int c = 0; c < 3; ++c)
            EXPECT_GT(now[c], previous[c]) << "elevation " << e << " channel " << c;
        previous = now;
    }
    // A clear-sky sun at the zenith gives roughly 900-1050 W/m^2 (green, ~ luminance).
    EXPECT_GT(direct_normal_irradiance_w_m2(90).y, 850);
    EXPECT_LT(direct_normal_irradiance_w_m2(90).y, 1100);
}

TEST(Sun, SunColourIsWarmerAtLowElevation) {
    // Red over blue grows as the sun sinks: more air, more blue scattered out.
    double previous_ratio = 0;
    for (double e = 90.0; e >= 0.5; e -= 0.5) {
        const glm::dvec3 i = direct_normal_irradiance_w_m2(e);
        const double ratio = i.x / i.z;
        EXPECT_GT(ratio, previous_ratio) << e;
        previous_ratio = ratio;
    }
    const glm::dvec3 low = direct_normal_irradiance_w_m2(2),
                     high = direct_normal_irradiance_w_m2(60);
    EXPECT_GT(low.x / low.z, 2.0 * high.x / high.z);
    EXPECT_GT(high.x / high.z, 1.0);  // even at noon the beam is a little warm
}

TEST(Sun, SkyScaleIsOneAtTheReferenceZeroAtNightAndMonotone) {
    EXPECT_NEAR(sky_scale(kSkyReferenceElevationDeg), 1.0, 1e-12);
    EXPECT_EQ(sky_scale(0.0), 0.0);
    EXPECT_EQ(sky_scale(-10.0), 0.0);
    double previous = 0;
    for (double e = 0.05; e <= 90.0; e += 0.05) {
        const double s = sky_scale(e);
        EXPECT_GT(s, previous) << e;
        previous = s;
    }
    // The sky is blue: at scale 1 the blue channel carries the most.
    const glm::dvec3 sky = sky_irradiance_at_scale_one_w_m2();
    EXPECT_GT(sky.z, sky.y);
    EXPECT_GT(sky.y, sky.x);
    EXPECT_NEAR(luminance(sky),
                luminance(diffuse_horizontal_irradiance_w_m2(kSkyReferenceElevationDeg)), 1e-12);
    // Clear-sky diffuse horizontal irradiance at 45 deg is of order 100 W/m^2.
    EXPECT_GT(luminance(sky), 50);
    EXPECT_LT(luminance(sky), 200);
}

// Due north to the last bit: atan2 gave -1e-15 degrees, and adding 360 to
// it rounded to 360 itself, an azimuth every manifest reader refuses.
TEST(Sun, AzimuthIsBelow360EvenWhenTheSunIsDueNorth) {
    const SunPosition p = sun_position({55.49, 110.49176491258142, 0}, 2024, 6, 21, 1000);
    EXPECT_GE(p.azimuth_deg, 0.0);
    EXPECT_LT(p.azimuth_deg, 360.0);
}

TEST(Sun, PolarNightAndMidnightSun) {
    const Location longyearbyen{78.22, 15.65, 1};
    const SunEvents winter = sun_events(longyearbyen, 2024, 12, 21);
    EXPECT_TRUE(winter.polar_night);
    EXPECT_FALSE(winter.sunrise_minute);
    for (int m = 0; m < 1440; m += 10)
        EXPECT_EQ(direct_normal_irradiance_w_m2(
                      sun_position(longyearbyen, 2024, 12, 21, m).elevation_deg),
                  glm::dvec3(0.0));
    const SunEvents summer = sun_events({78.22, 15.65, 2}, 2024, 6, 21);
    EXPECT_TRUE(summer.midnight_sun);
    EXPECT_FALSE(summer.polar_night);
    const SunEvents mcmurdo = sun_events({-77.85, 166.67, 13}, 2030, 12, 21);
    EXPECT_TRUE(mcmurdo.midnight_sun);
}

TEST(Sun, SunriseAndSunsetMatchPyEphemWithinAMinute) {
    const auto path = test::source_root() / "tests" / "data" / "sunrise_reference.tsv";
    std::ifstream in(path);
    ASSERT_TRUE(in) << path;
    std::string line;
    int compared = 0;
    double worst_minutes = 0;
    while (std::getline(in, line)) {
        if (line.empty() || line[0] == '#' || line.rfind("latitude", 0) == 0) continue;
        std::istringstream s(line);
        Location l;
        std::string date, rise, set;
        s >> l.latitude_deg >> l.longitude_deg >> l.utc_offset_hours >> date >> rise >> set;
        int y, mo, d;
        std::sscanf(date.c_str(), "%d-%d-%d", &y, &mo, &d);
        const SunEvents e = sun_events(l, y, mo, d);
        // PyEphem's "next setting" after local midnight is the first one of the day.
        for (const auto& [reference, mine] :
             {std::pair{rise, e.sunrise_minute}, std::pair{set, e.sunset_minute}}) {
            if (reference == "none") {
                EXPECT_FALSE(mine) << date << " lat " << l.latitude_deg;
                continue;
            }
            ASSERT_TRUE(mine) << date << " lat " << l.latitude_deg;
            // One minute: NOAA's own stated accuracy for rise and set times.
            EXPECT_NEAR(*mine, std::stod(reference), 1.0) << date << " lat " << l.latitude_deg;
            worst_minutes = std::max(worst_minutes, std::abs(*mine - std::stod(reference)));
            ++compared;
        }
    }
    EXPECT_GT(compared, 20);
    std::printf("compared %d sunrises and sunsets: worst error %.2f minutes\n", compared,
                worst_minutes);
}

}  // namespace
}  // namespace sunlapse
