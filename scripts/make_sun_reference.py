#!/usr/bin/python3
"""Independent reference for sunlapse's sun (tests/SunTest.cpp, tests/PlanTest.cpp).

PyEphem (libastro, Debian's python3-ephem) gives the sun's topocentric
position for places in both hemispheres, at the equator and inside both polar
circles, on dates from 1950 to 2100, every 30 local minutes:

  /usr/bin/python3 scripts/make_sun_reference.py positions > tests/data/sun_reference.tsv
  /usr/bin/python3 scripts/make_sun_reference.py events > tests/data/sunrise_reference.tsv

Columns of `positions`: latitude, longitude (deg, east +), UTC offset (h),
local date, local clock minute, geometric elevation (no refraction:
pressure 0), apparent elevation (PyEphem's refraction at 1010 hPa, 10 C),
azimuth (deg clockwise from north).
`events`: sunrise and sunset in local clock minutes of that date, the upper
limb on the horizon with 34' of refraction (USNO's convention: pressure 0,
horizon -0:34), or "none".
"""
import datetime
import math
import sys

import ephem

# name, latitude, longitude, utc offset (hours), local dates
PLACES = [
    ("Kolding", 55.49, 9.47, 2.0, ["2024-06-21", "1950-03-20"]),
    ("Kolding winter", 55.49, 9.47, 1.0, ["2024-12-21"]),
    ("Sydney", -33.87, 151.21, 11.0, ["1975-01-15"]),
    ("Sydney winter", -33.87, 151.21, 10.0, ["2099-07-01"]),
    ("Quito", -0.18, -78.47, -5.0, ["2000-03-20", "2050-09-23"]),
    ("Singapore", 1.35, 103.82, 8.0, ["1988-12-01"]),
    ("Longyearbyen", 78.22, 15.65, 2.0, ["2024-06-21", "1990-04-15"]),
    ("Longyearbyen winter", 78.22, 15.65, 1.0, ["2024-12-21"]),
    ("McMurdo", -77.85, 166.67, 13.0, ["2030-12-21"]),
    ("McMurdo winter", -77.85, 166.67, 12.0, ["2030-06-21"]),
    ("Honolulu", 21.31, -157.86, -10.0, ["2065-05-27"]),
    ("Buenos Aires", -34.60, -58.38, -3.0, ["2100-12-31"]),
    ("Reykjavik", 64.15, -21.94, 0.0, ["1960-06-21"]),
    ("Mumbai", 19.08, 72.88, 5.5, ["2010-02-14"]),
    ("Cape Town", -33.92, 18.42, 2.0, ["2075-11-11"]),
]


def observer(lat, lon, pressure_hpa, temp_c=10.0):
    o = ephem.Observer()
    o.lat = str(lat)
    o.lon = str(lon)
    o.elevation = 0
    o.pressure = pressure_hpa
    o.temp = temp_c
    return o


def local_midnight_ut(date, offset_h):
    d = datetime.datetime.strptime(date, "%Y-%m-%d")
    return d - datetime.timedelta(hours=offset_h)


def positions():
    print("# /usr/bin/python3 scripts/make_sun_reference.py positions > tests/data/sun_reference.tsv"
          "  (PyEphem %s)" % ephem.__version__)
    print("latitude\tlongitude\tutc_offset_hours\tdate\tminute\tgeometric_elevation_deg"
          "\tapparent_elevation_deg\tazimuth_deg")
    for _, lat, lon, offset, dates in PLACES:
        for date in dates:
            midnight = local_midnight_ut(date, offset)
            for minute in range(0, 1440, 30):
                when = ephem.Date(midnight + datetime.timedelta(minutes=minute))
                geometric = observer(lat, lon, 0.0)
                geometric.date = when
                sun = ephem.Sun(geometric)
                geo_alt = math.degrees(sun.alt)
                azimuth = math.degrees(sun.az)
                apparent = observer(lat, lon, 1010.0)
                apparent.date = when
                app_alt = math.degrees(ephem.Sun(apparent).alt)
                print("%.4f\t%.4f\t%.1f\t%s\t%d\t%.5f\t%.5f\t%.5f"
                      % (lat, lon, offset, date, minute, geo_alt, app_alt, azimuth))


def events():
    print("# /usr/bin/python3 scripts/make_sun_reference.py events > tests/data/sunrise_reference.tsv"
          "  (PyEphem %s)" % ephem.__version__)
    print("latitude\tlongitude\tutc_offset_hours\tdate\tsunrise_minute\tsunset_minute")
    for _, lat, lon, offset, dates in PLACES:
        for date in dates:
            midnight = local_midnight_ut(date, offset)
            o = observer(lat, lon, 0.0)
            o.horizon = "-0:34"
            o.date = ephem.Date(midnight)
            out = []
            for method in (o.next_rising, o.next_setting):
                try:
                    t = method(ephem.Sun()).datetime()
                    minute = (t - midnight).total_seconds() / 60.0
                    out.append("%.2f" % minute if minute < 1440 else "none")
                except (ephem.AlwaysUpError, ephem.NeverUpError):
                    out.append("none")
            print("%.4f\t%.4f\t%.1f\t%s\t%s\t%s" % (lat, lon, offset, date, out[0], out[1]))


if __name__ == "__main__":
    {"positions": positions, "events": events}[sys.argv[1] if len(sys.argv) > 1 else "positions"]()
