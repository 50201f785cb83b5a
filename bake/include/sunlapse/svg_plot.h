// A small line chart written as SVG by hand: title, axis labels, linear or
// log y, several coloured series, a legend. No plotting library: the output
// is plain text any browser shows. Used by `plan --plot` and the importer's
// reports; several charts stack into one document with svg_document().
#pragma once

#include <filesystem>
#include <functional>
#include <optional>
#include <string>
#include <vector>

namespace sunlapse {

struct SvgSeries {
    std::string label;              // legend text
    std::string color = "#1f77b4";  // any SVG colour
    std::vector<double> x,
        y;  // same length; non-finite y (or y <= 0 on a log axis) breaks the line
    bool dashed = false;
    bool markers = false;  // a dot at every point
    bool line = true;      // false: the dots alone (with markers), a scatter
};

class SvgPlot {
  public:
    std::string title;
    std::string x_label, y_label;
    bool log_y = false;
    // Axis ranges; unset means from the data (y includes 0 on a linear axis
    // when all data are >= 0, so magnitudes read honestly).
    std::optional<double> x_min, x_max, y_min, y_max;
    // Tick spacing on x; unset picks 1, 2 or 5 times a power of ten.
    std::optional<double> x_tick_step;
    // How x tick values print (e.g. minutes as HH:MM); default %g.
    std::function<std::string(double)> x_tick_format;

    void add(SvgSeries series) { series_.push_back(std::move(series)); }
    const std::vector<SvgSeries>& series() const { return series_; }

    // The chart as an SVG <g> placed at (left, top) with the given size in px.
    std::string svg_group(double left, double top, double width, double height) const;
    // The chart alone as a whole SVG document.
    std::string svg(int width = 800, int height = 400) const;

  private:
    std::vector<SvgSeries> series_;
};

// A chart over a day's minutes: x labelled "local time", ticks every two
// hours as HH:MM.
SvgPlot day_plot(const std::string& title, const std::string& y_label);

// How many of `minutes` fall in each hour of the day (minute / 60, clamped
// to 0..23), as 24 points at the hours' middles for a day_plot().
SvgSeries hourly_counts(std::string label, std::string color, const std::vector<int>& minutes);

// Charts stacked vertically in one SVG document, each panel_height px tall.
std::string svg_document(const std::vector<SvgPlot>& charts, int width = 800,
                         int panel_height = 300);

// Writes SVG text atomically; throws Error unless the path ends in .svg.
void write_svg_file(const std::filesystem::path& path, const std::string& svg_text);

}  // namespace sunlapse
