// The sun: where it is (NOAA's solar-position algorithm, after Meeus) and how
// much light it and the clear sky give (Kasten–Young air mass, a Meinel-type
// attenuation per RGB channel). docs/sun.md gives every formula and constant
// and the accuracy measured against PyEphem.
//
// Axes are glTF's: +X east, +Y up, -Z north. Minutes are local clock minutes
// since midnight of the given civil date at the location's UTC offset.
#pragma once

#include <glm/vec3.hpp>
#include <optional>

#include "sunlapse/manifest.h"  // Location

namespace sunlapse {

struct SunPosition {
    double geometric_elevation_deg = 0;  // of the sun's centre, without refraction
    double elevation_deg = 0;            // apparent: geometric + standard refraction
    double azimuth_deg = 0;              // clockwise from north, [0, 360)
    glm::dvec3 direction{0, 1, 0};       // unit vector toward the apparent sun, glTF axes
};

// Solar position at a local clock time. minutes_local may lie outside
// [0, 1440); it then means that many minutes from the date's midnight.
SunPosition sun_position(const Location& location, int year, int month, int day,
                         double minutes_local);

// Standard atmospheric refraction (NOAA's piecewise fit, about 1010 hPa, 10 °C),
// in degrees, to add to a geometric elevation.
double refraction_deg(double geometric_elevation_deg);

// glTF-axes unit vector for an elevation and an azimuth clockwise from north.
glm::dvec3 direction_from_elevation_azimuth(double elevation_deg, double azimuth_deg);

// Relative optical air mass at an apparent elevation (Kasten & Young 1989);
// 1 at the zenith, about 38 at the horizon. Undefined below the horizon.
double air_mass_kasten_young(double apparent_elevation_deg);

// Clear-sky direct-normal irradiance, linear RGB in W/m^2, on a surface facing
// the sun. Zero when the apparent elevation is at or below 0.
glm::dvec3 direct_normal_irradiance_w_m2(double apparent_elevation_deg);

// Clear-sky diffuse horizontal irradiance from the same model, linear RGB W/m^2.
// Zero at or below the horizon (twilight is not modelled).
glm::dvec3 diffuse_horizontal_irradiance_w_m2(double apparent_elevation_deg);

// The elevation at which sky_scale is 1: the sky image is rendered for this sun.
inline constexpr double kSkyReferenceElevationDeg = 45.0;

// Horizontal irradiance of the sky at scale 1, i.e. the diffuse horizontal
// irradiance at kSkyReferenceElevationDeg. A uniform sky of radiance
// sky_irradiance / pi gives exactly this on a horizontal surface.
glm::dvec3 sky_irradiance_at_scale_one_w_m2();

// Luminance (Rec. 709 weights) of the diffuse horizontal irradiance at this
// elevation over that at the reference elevation; 0 at night.
double sky_scale(double apparent_elevation_deg);

// Rec. 709 / sRGB-primaries luminance weights.
double luminance(const glm::dvec3& rgb);

// Sunrise and sunset of a civil date in local clock minutes: when the upper
// limb touches the horizon (geometric elevation of the centre -0.833°, the
// usual almanac convention). Searched over the local day [0, 1440).
struct SunEvents {
    std::optional<double> sunrise_minute;
    std::optional<double> sunset_minute;
    bool midnight_sun = false;  // up all day: no sunrise or sunset
    bool polar_night = false;   // down all day: no sunrise or sunset
};
SunEvents sun_events(const Location& location, int year, int month, int day);

}  // namespace sunlapse
