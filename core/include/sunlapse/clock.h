// The one way sunlapse writes a minute of the day as a clock: every verb's
// messages, the viewer's label and screenshot names, the plots' ticks, the
// planner's sunrise and sunset. (Its inverse for --time is
// parse_clock_time() in render_options.h.)
#pragma once

#include <cmath>
#include <cstdio>
#include <string>

namespace sunlapse {

// "HH:MM" of `minute` (local clock minutes since midnight) as a clock shows
// it: the minute that has begun, 785.7 is "13:05" (so 599.5 is not yet
// "10:00"). An almanac's sunrise, rounded to the nearest minute, is
// clock_text(std::round(m)). The day's end, 1440, is "24:00" (a pack's last
// minute may be it); a minute beyond the day wraps onto the clock (1450 is
// "00:10", -5 is "23:55").
inline std::string clock_text(double minute) {
    long m = long(std::floor(minute));
    if (m < 0 || m > 1440) m = ((m % 1440) + 1440) % 1440;
    char text[16];
    std::snprintf(text, sizeof text, "%02ld:%02ld", m / 60, m % 60);
    return text;
}

}  // namespace sunlapse
