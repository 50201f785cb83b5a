// NOAA's solar position (the equations of its Solar Calculator spreadsheet,
// after Meeus, "Astronomical Algorithms") and a small clear-sky model. The
// formulas and constants are in docs/sun.md; keep the two in step.
#include "sunlapse/sun.h"

#include <algorithm>
#include <array>
#include <cassert>
#include <cmath>
#include <numbers>

namespace sunlapse {

namespace {

constexpr double kPi = std::numbers::pi;
double radians(double deg) {
    return deg * kPi / 180.0;
}
double degrees(double rad) {
    return rad * 180.0 / kPi;
}
double wrap_360(double deg) {
    const double w = std::fmod(deg, 360.0);
    // -1e-15 + 360 rounds to 360 itself, which is outside [0, 360).
    return w < 0 ? (w + 360.0 < 360.0 ? w + 360.0 : 0.0) : w;
}

// Julian day number at 0h UT of a Gregorian calendar date (Meeus ch. 7).
double julian_day_at_midnight_ut(int year, int month, int day) {
    if (month <= 2) {
        year -= 1;
        month += 12;
    }
    const int a = year / 100;
    const int b = 2 - a + a / 4;
    return std::floor(365.25 * (year + 4716)) + std::floor(30.6001 * (month + 1)) + day + b -
           1524.5;
}

// The sun's declination and the equation of time at a Julian day (UT).
struct SolarCoordinates {
    double declination_deg;
    double equation_of_time_minutes;
};

SolarCoordinates solar_coordinates(double julian_day_ut) {
    const double t = (julian_day_ut - 2451545.0) / 36525.0;  // Julian centuries from J2000
    const double mean_longitude_deg = wrap_360(280.46646 + t * (36000.76983 + t * 0.0003032));
    const double mean_anomaly_deg = 357.52911 + t * (35999.05029 - 0.0001537 * t);
    const double eccentricity = 0.016708634 - t * (0.000042037 + 0.0000001267 * t);
    const double m = radians(mean_anomaly_deg);
    const double equation_of_centre_deg = std::sin(m) * (1.914602 - t * (0.004817 + 0.000014 * t)) +
                                          std::sin(2 * m) * (0.019993 - 0.000101 * t) +
                                          std::sin(3 * m) * 0.000289;
    const double true_longitude_deg = mean_longitude_deg + equation_of_centre_deg;
    // Nutation and aberration, through the longitude of the Moon's ascending node.
    const double omega = radians(125.04 - 1934.136 * t);
    const double apparent_longitude_deg = true_longitude_deg - 0.00569 - 0.00478 * std::sin(omega);
    const double mean_obliquity_deg =
        23.0 + (26.0 + (21.448 - t * (46.815 + t * (0.00059 - t * 0.001813))) / 60.0) / 60.0;
    const double obliquity = radians(mean_obliquity_deg + 0.00256 * std::cos(omega));
    const double lambda = radians(apparent_longitude_deg);
    const double declination = std::asin(std::sin(obliquity) * std::sin(lambda));

    const double y = std::pow(std::tan(obliquity / 2), 2);
    const double l0 = radians(mean_longitude_deg);
    const double e = eccentricity;
    const double eot_rad = y * std::sin(2 * l0) - 2 * e * std::sin(m) +
                           4 * e * y * std::sin(m) * std::cos(2 * l0) -
                           0.5 * y * y * std::sin(4 * l0) - 1.25 * e * e * std::sin(2 * m);
    return {degrees(declination), 4.0 * degrees(eot_rad)};
}

// Wavelengths that stand for the R, G, B channels (micrometres).
constexpr std::array<double, 3> kChannelWavelengthUm = {0.610, 0.550, 0.465};
// Above the atmosphere the sun is white in our RGB: each channel carries the
// broadband solar constant, so the luminance of the beam is its W/m^2.
constexpr double kSolarConstantW_m2 = 1353.0;  // Meinel's value
// Meinel's broadband transmittance 0.7 per unit air mass^0.678 sets the total
// optical depth at 550 nm; Rayleigh's lambda^-4 law and an Angstrom aerosol
// term (exponent 1.3) spread it over the channels.
constexpr double kMeinelExponent = 0.678;
constexpr double kAngstromExponent = 1.3;
// Share of the light scattered out of the beam that reaches the ground as
// diffuse sky light (the rest is scattered back to space or absorbed).
constexpr double kDiffuseFraction = 0.3;

double rayleigh_optical_depth(double wavelength_um) {
    // Hansen & Travis (1974) fit for the standard atmosphere at sea level.
    const double l2 = wavelength_um * wavelength_um;
    return 0.008569 / (l2 * l2) * (1.0 + 0.0113 / l2 + 0.00013 / (l2 * l2));
}

glm::dvec3 optical_depth_per_channel() {
    const double total_at_550 = -std::log(0.7);
    const double aerosol_at_550 = total_at_550 - rayleigh_optical_depth(0.550);
    glm::dvec3 tau;
    for (int c = 0; c < 3; ++c) {
        const double l = kChannelWavelengthUm[c];
        tau[c] =
            rayleigh_optical_depth(l) + aerosol_at_550 * std::pow(l / 0.550, -kAngstromExponent);
    }
    return tau;
}

glm::dvec3 beam_transmittance(double apparent_elevation_deg) {
    static const glm::dvec3 tau = optical_depth_per_channel();
    const double am = std::pow(air_mass_kasten_young(apparent_elevation_deg), kMeinelExponent);
    return {std::exp(-tau.x * am), std::exp(-tau.y * am), std::exp(-tau.z * am)};
}

}  // namespace

double refraction_deg(double geometric_elevation_deg) {
    const double e = geometric_elevation_deg;
    double arcsec = 0;
    if (e > 85.0) {
        arcsec = 0;
    } else if (e > 5.0) {
        const double t = std::tan(radians(e));
        arcsec = 58.1 / t - 0.07 / (t * t * t) + 0.000086 / std::pow(t, 5);
    } else if (e > -0.575) {
        arcsec = 1735.0 + e * (-518.2 + e * (103.4 + e * (-12.79 + e * 0.711)));
    } else {
        arcsec = -20.772 / std::tan(radians(e));
    }
    return arcsec / 3600.0;
}

glm::dvec3 direction_from_elevation_azimuth(double elevation_deg, double azimuth_deg) {
    const double el = radians(elevation_deg), az = radians(azimuth_deg);
    // East is +X, north is -Z.
    return {std::cos(el) * std::sin(az), std::sin(el), -std::cos(el) * std::cos(az)};
}

SunPosition sun_position(const Location& location, int year, int month, int day,
                         double minutes_local) {
    const double minutes_ut = minutes_local - 60.0 * location.utc_offset_hours;
    const double jd = julian_day_at_midnight_ut(year, month, day) + minutes_ut / 1440.0;
    const SolarCoordinates sc = solar_coordinates(jd);

    // Hour angle from true solar time: the sun is south (north) at 0°.
    const double true_solar_minutes =
        minutes_ut + sc.equation_of_time_minutes + 4.0 * location.longitude_deg;
    const double hour_angle = radians(true_solar_minutes / 4.0 - 180.0);
    const double lat = radians(location.latitude_deg);
    const double dec = radians(sc.declination_deg);

    // East-north-up components of the unit vector toward the sun; atan2 keeps
    // the azimuth well defined near the poles, where NOAA's acos form is not.
    const double up =
        std::sin(lat) * std::sin(dec) + std::cos(lat) * std::cos(dec) * std::cos(hour_angle);
    const double east = -std::cos(dec) * std::sin(hour_angle);
    const double north =
        std::sin(dec) * std::cos(lat) - std::cos(dec) * std::sin(lat) * std::cos(hour_angle);

    SunPosition p;
    p.geometric_elevation_deg = degrees(std::asin(std::clamp(up, -1.0, 1.0)));
    p.elevation_deg = p.geometric_elevation_deg + refraction_deg(p.geometric_elevation_deg);
    p.azimuth_deg = wrap_360(degrees(std::atan2(east, north)));
    p.direction = direction_from_elevation_azimuth(p.elevation_deg, p.azimuth_deg);
    return p;
}

double air_mass_kasten_young(double apparent_elevation_deg) {
    const double zenith_deg = 90.0 - apparent_elevation_deg;
    return 1.0 /
           (std::cos(radians(zenith_deg)) + 0.50572 * std::pow(96.07995 - zenith_deg, -1.6364));
}

glm::dvec3 direct_normal_irradiance_w_m2(double apparent_elevation_deg) {
    if (!(apparent_elevation_deg > 0.0)) return glm::dvec3(0.0);
    return kSolarConstantW_m2 * beam_transmittance(std::min(apparent_elevation_deg, 90.0));
}

glm::dvec3 diffuse_horizontal_irradiance_w_m2(double apparent_elevation_deg) {
    if (!(apparent_elevation_deg > 0.0)) return glm::dvec3(0.0);
    const double el = std::min(apparent_elevation_deg, 90.0);
    // What the beam loses to scattering, a fixed share of it reaching the
    // ground, over a horizontal surface.
    return kDiffuseFraction * kSolarConstantW_m2 * std::sin(radians(el)) *
           (glm::dvec3(1.0) - beam_transmittance(el));
}

double luminance(const glm::dvec3& rgb) {
    return 0.2126 * rgb.x + 0.7152 * rgb.y + 0.0722 * rgb.z;
}

glm::dvec3 sky_irradiance_at_scale_one_w_m2() {
    return diffuse_horizontal_irradiance_w_m2(kSkyReferenceElevationDeg);
}

double sky_scale(double apparent_elevation_deg) {
    return luminance(diffuse_horizontal_irradiance_w_m2(apparent_elevation_deg)) /
           luminance(sky_irradiance_at_scale_one_w_m2());
}

SunEvents sun_events(const Location& location, int year, int month, int day) {
    // Upper limb on the horizon: 34' of refraction plus 16' of semi-diameter.
    constexpr double kHorizonDeg = -0.833;
    auto height = [&](double minute) {
        return sun_position(location, year, month, day, minute).geometric_elevation_deg -
               kHorizonDeg;
    };
    auto crossing = [&](double a, double b) {
        double fa = height(a);
        for (int i = 0; i < 40; ++i) {
            const double mid = 0.5 * (a + b);
            const double fm = height(mid);
            if ((fm > 0) == (fa > 0)) {
                a = mid;
                fa = fm;
            } else {
                b = mid;
            }
        }
        return 0.5 * (a + b);
    };
    SunEvents events;
    constexpr double kStepMinutes = 2.0;
    bool any_up = false, any_down = false;
    double previous = height(0.0);
    for (double m = kStepMinutes; m <= 1440.0; m += kStepMinutes) {
        const double current = height(m);
        (previous > 0 ? any_up : any_down) = true;
        if (previous <= 0 && current > 0 && !events.sunrise_minute)
            events.sunrise_minute = crossing(m - kStepMinutes, m);
        if (previous > 0 && current <= 0) events.sunset_minute = crossing(m - kStepMinutes, m);
        previous = current;
    }
    events.midnight_sun = any_up && !any_down;
    events.polar_night = any_down && !any_up;
    return events;
}

}  // namespace sunlapse
