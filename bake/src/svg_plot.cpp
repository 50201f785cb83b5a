#include "sunlapse/svg_plot.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <limits>
#include <sstream>

#include "sunlapse/clock.h"
#include "sunlapse/error.h"
#include "sunlapse/files.h"

namespace sunlapse {

namespace {

std::string escape(const std::string& text) {
    std::string out;
    for (char c : text) {
        switch (c) {
            case '&':
                out += "&amp;";
                break;
            case '<':
                out += "&lt;";
                break;
            case '>':
                out += "&gt;";
                break;
            case '"':
                out += "&quot;";
                break;
            default:
                out += c;
        }
    }
    return out;
}

std::string num(double v) {
    char text[32];
    std::snprintf(text, sizeof text, "%.2f", v);
    return text;
}

std::string tick_text(double v) {
    if (std::abs(v) < 1e-12) v = 0;  // no "-0" or "1e-17" at the origin
    char text[32];
    std::snprintf(text, sizeof text, "%g", v);
    return text;
}

// 1, 2 or 5 times a power of ten, giving about `count` intervals over span.
double nice_step(double span, int count) {
    if (!(span > 0)) return 1;
    const double raw = span / count;
    const double power = std::pow(10.0, std::floor(std::log10(raw)));
    const double f = raw / power;
    return (f < 1.5 ? 1 : f < 3.5 ? 2 : f < 7.5 ? 5 : 10) * power;
}

struct Range {
    double lo = std::numeric_limits<double>::infinity();
    double hi = -std::numeric_limits<double>::infinity();
    void add(double v) {
        lo = std::min(lo, v);
        hi = std::max(hi, v);
    }
    bool valid() const { return lo <= hi; }
};

}  // namespace

std::string SvgPlot::svg_group(double left, double top, double width, double height) const {
    // Margins for tick labels, axis labels, the title and the legend.
    const double ml = 70, mr = 150, mt = 30, mb = 45;
    const double pw = std::max(10.0, width - ml - mr), ph = std::max(10.0, height - mt - mb);

    Range xr, yr;
    for (const SvgSeries& s : series_) {
        for (std::size_t i = 0; i < std::min(s.x.size(), s.y.size()); ++i) {
            if (!std::isfinite(s.x[i]) || !std::isfinite(s.y[i])) continue;
            if (log_y && s.y[i] <= 0) continue;
            xr.add(s.x[i]);
            yr.add(s.y[i]);
        }
    }
    if (!xr.valid()) xr = {0, 1};
    if (!yr.valid()) yr = log_y ? Range{1, 10} : Range{0, 1};
    if (!log_y && yr.lo >= 0) yr.lo = 0;
    double x0 = x_min.value_or(xr.lo), x1 = x_max.value_or(xr.hi);
    double y0 = y_min.value_or(yr.lo), y1 = y_max.value_or(yr.hi);
    if (log_y) {
        y0 = std::pow(10.0, std::floor(std::log10(std::max(y0, 1e-300))));
        y1 = std::pow(10.0, std::ceil(std::log10(std::max(y1, 1e-300))));
        if (y1 <= y0) y1 = y0 * 10;
    } else if (!y_max) {
        // Round the top up to a tick so the highest curve does not touch the frame.
        const double step = nice_step(y1 - y0, 5);
        y1 = std::ceil(y1 / step - 1e-9) * step;
        if (!y_min) y0 = std::floor(y0 / step + 1e-9) * step;
    }
    if (x1 <= x0) x1 = x0 + 1;
    if (y1 <= y0) y1 = y0 + 1;

    auto px = [&](double x) { return left + ml + (x - x0) / (x1 - x0) * pw; };
    auto py = [&](double y) {
        const double t = log_y
                             ? (std::log10(y) - std::log10(y0)) / (std::log10(y1) - std::log10(y0))
                             : (y - y0) / (y1 - y0);
        return top + mt + (1 - t) * ph;
    };

    std::ostringstream o;
    o << "<g font-family=\"sans-serif\" font-size=\"12\">\n";
    o << "<text x=\"" << num(left + ml + pw / 2) << "\" y=\"" << num(top + 18)
      << "\" text-anchor=\"middle\" font-size=\"15\" font-weight=\"bold\">" << escape(title)
      << "</text>\n";
    // Grid and ticks.
    const double xs = x_tick_step.value_or(nice_step(x1 - x0, 8));
    for (double x = std::ceil(x0 / xs - 1e-9) * xs; x <= x1 + 1e-9 * xs; x += xs) {
        o << "<line x1=\"" << num(px(x)) << "\" y1=\"" << num(top + mt) << "\" x2=\"" << num(px(x))
          << "\" y2=\"" << num(top + mt + ph) << "\" stroke=\"#ddd\"/>\n";
        o << "<text x=\"" << num(px(x)) << "\" y=\"" << num(top + mt + ph + 16)
          << "\" text-anchor=\"middle\">" << escape(x_tick_format ? x_tick_format(x) : tick_text(x))
          << "</text>\n";
    }
    std::vector<double> yticks;
    if (log_y) {
        for (double y = y0; y <= y1 * 1.0001; y *= 10) yticks.push_back(y);
    } else {
        const double ys = nice_step(y1 - y0, 5);
        for (double y = std::ceil(y0 / ys - 1e-9) * ys; y <= y1 + 1e-9 * ys; y += ys)
            yticks.push_back(y);
    }
    for (double y : yticks) {
        o << "<line x1=\"" << num(left + ml) << "\" y1=\"" << num(py(y)) << "\" x2=\""
          << num(left + ml + pw) << "\" y2=\"" << num(py(y)) << "\" stroke=\"#ddd\"/>\n";
        o << "<text x=\"" << num(left + ml - 6) << "\" y=\"" << num(py(y) + 4)
          << "\" text-anchor=\"end\">" << tick_text(y) << "</text>\n";
    }
    // Frame and axis labels.
    o << "<rect x=\"" << num(left + ml) << "\" y=\"" << num(top + mt) << "\" width=\"" << num(pw)
      << "\" height=\"" << num(ph) << "\" fill=\"none\" stroke=\"#333\"/>\n";
    o << "<text x=\"" << num(left + ml + pw / 2) << "\" y=\"" << num(top + mt + ph + 36)
      << "\" text-anchor=\"middle\">" << escape(x_label) << "</text>\n";
    const double ylx = left + 16, yly = top + mt + ph / 2;
    o << "<text x=\"" << num(ylx) << "\" y=\"" << num(yly)
      << "\" text-anchor=\"middle\" transform=\"rotate(-90 " << num(ylx) << " " << num(yly)
      << ")\">" << escape(y_label) << "</text>\n";

    // Series. Points outside an explicit axis range are dropped and y is
    // clamped to the frame, rather than using <clipPath>, which some SVG
    // rasterisers (ImageMagick's) do not honour. A gap in the data breaks the line.
    for (const SvgSeries& s : series_) {
        std::string path;
        bool pen_down = false;
        std::ostringstream dots;
        const auto dot = [&](double x, double y) {
            dots << "<circle cx=\"" << num(px(x)) << "\" cy=\"" << num(py(y))
                 << "\" r=\"2.5\" fill=\"" << escape(s.color) << "\"/>\n";
        };
        // A line's lone point (one frame, or one between gaps) is a move
        // without a stroke, which draws nothing: it gets a dot instead.
        int segment_points = 0;
        double last_x = 0, last_y = 0;
        const auto end_segment = [&] {
            if (segment_points == 1 && s.line && !s.markers) dot(last_x, last_y);
            segment_points = 0;
        };
        for (std::size_t i = 0; i < std::min(s.x.size(), s.y.size()); ++i) {
            const bool ok = std::isfinite(s.x[i]) && std::isfinite(s.y[i]) &&
                            (!log_y || s.y[i] > 0) && s.x[i] >= x0 && s.x[i] <= x1;
            if (!ok) {
                pen_down = false;
                end_segment();
                continue;
            }
            const double y = std::clamp(s.y[i], y0, y1);
            path += (pen_down ? "L" : "M") + num(px(s.x[i])) + " " + num(py(y)) + " ";
            pen_down = true;
            ++segment_points;
            last_x = s.x[i], last_y = y;
            if (s.markers) dot(s.x[i], y);
        }
        end_segment();
        o << "<g>";
        if (!path.empty() && s.line)
            o << "<path d=\"" << path << "\" fill=\"none\" stroke=\"" << escape(s.color)
              << "\" stroke-width=\"2\"" << (s.dashed ? " stroke-dasharray=\"6 4\"" : "") << "/>";
        o << dots.str() << "</g>\n";
    }
    // Legend to the right of the plot.
    for (std::size_t i = 0; i < series_.size(); ++i) {
        const double lx = left + ml + pw + 12, ly = top + mt + 12 + 18 * double(i);
        if (series_[i].line)
            o << "<line x1=\"" << num(lx) << "\" y1=\"" << num(ly) << "\" x2=\"" << num(lx + 24)
              << "\" y2=\"" << num(ly) << "\" stroke=\"" << escape(series_[i].color)
              << "\" stroke-width=\"2\"" << (series_[i].dashed ? " stroke-dasharray=\"6 4\"" : "")
              << "/>\n";
        else
            o << "<circle cx=\"" << num(lx + 12) << "\" cy=\"" << num(ly) << "\" r=\"3\" fill=\""
              << escape(series_[i].color) << "\"/>\n";
        o << "<text x=\"" << num(lx + 30) << "\" y=\"" << num(ly + 4) << "\">"
          << escape(series_[i].label) << "</text>\n";
    }
    o << "</g>\n";
    return o.str();
}

SvgPlot day_plot(const std::string& title, const std::string& y_label) {
    SvgPlot plot;
    plot.title = title;
    plot.x_label = "local time";
    plot.y_label = y_label;
    plot.x_tick_step = 120;
    plot.x_tick_format = clock_text;
    return plot;
}

SvgSeries hourly_counts(std::string label, std::string color, const std::vector<int>& minutes) {
    SvgSeries series{std::move(label), std::move(color)};
    std::vector<int> counts(24, 0);
    for (int m : minutes) ++counts[std::size_t(std::clamp(m / 60, 0, 23))];
    for (int h = 0; h < 24; ++h) {
        series.x.push_back(h * 60.0 + 30.0);
        series.y.push_back(counts[std::size_t(h)]);
    }
    return series;
}

std::string SvgPlot::svg(int width, int height) const {
    return svg_document({*this}, width, height);
}

std::string svg_document(const std::vector<SvgPlot>& charts, int width, int panel_height) {
    const int height = panel_height * int(std::max<std::size_t>(charts.size(), 1));
    std::ostringstream o;
    o << "<?xml version=\"1.0\" encoding=\"UTF-8\"?>\n"
      << "<svg xmlns=\"http://www.w3.org/2000/svg\" width=\"" << width << "\" height=\"" << height
      << "\" viewBox=\"0 0 " << width << " " << height << "\">\n"
      << "<rect width=\"100%\" height=\"100%\" fill=\"white\"/>\n";
    for (std::size_t i = 0; i < charts.size(); ++i)
        o << charts[i].svg_group(0, double(i) * panel_height, width, panel_height);
    o << "</svg>\n";
    return o.str();
}

void write_svg_file(const std::filesystem::path& path, const std::string& svg_text) {
    if (lower_extension(path) != ".svg")
        throw Error(path.string() + ": plots are written as SVG; name the file *.svg");
    write_text_file(path, svg_text);
}

}  // namespace sunlapse
