#include "sunlapse/progress.h"

#include <unistd.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <iostream>

namespace sunlapse {

Progress::Progress(std::string label, int total, std::optional<bool> terminal)
    : Progress(std::move(label), total, std::cerr,
               terminal.value_or(::isatty(STDERR_FILENO) != 0)) {}

Progress::Progress(std::string label, int total, std::ostream& out, bool terminal,
                   double plain_interval_seconds)
    : label_(std::move(label)),
      total_(std::max(0, total)),
      out_(&out),
      terminal_(terminal),
      plain_interval_seconds_(std::max(0.0, plain_interval_seconds)),
      start_(std::chrono::steady_clock::now()) {
    if (terminal_) draw();
}

Progress::~Progress() {
    finish();
}

double Progress::elapsed_seconds() const {
    return std::chrono::duration<double>(std::chrono::steady_clock::now() - start_).count();
}

double Progress::items_per_minute() const {
    const double seconds = elapsed_seconds();
    return done_ > 0 && seconds > 0 ? 60.0 * done_ / seconds : 0.0;
}

double Progress::eta_seconds() const {
    const double rate = items_per_minute();
    return rate > 0 ? 60.0 * (total_ - done_) / rate : -1.0;
}

std::string format_duration(double seconds) {
    const long s = std::lround(std::max(0.0, seconds));
    char text[32];
    if (s < 60)
        std::snprintf(text, sizeof text, "%lds", s);
    else if (s < 3600)
        std::snprintf(text, sizeof text, "%ldm %02lds", s / 60, s % 60);
    else
        std::snprintf(text, sizeof text, "%ldh %02ldm", s / 3600, (s % 3600) / 60);
    return text;
}

std::string format_rate(double items_per_minute) {
    const bool per_second = items_per_minute >= 600;
    const double value = per_second ? items_per_minute / 60 : items_per_minute;
    char text[48];
    // Three significant digits below 1000, whole numbers from where "%.3g"
    // would round to 1000 and write "1e+03".
    std::snprintf(text, sizeof text, value < 999.5 ? "%.3g %s" : "%.0f %s", value,
                  per_second ? "per second" : "per minute");
    return text;
}

std::string Progress::status_text() const {
    std::string text = std::to_string(done_) + "/" + std::to_string(total_);
    const double rate = items_per_minute();
    if (rate > 0) {
        text += ", " + format_rate(rate);
        if (done_ < total_) text += ", ETA " + format_duration(eta_seconds());
    }
    return text;
}

void Progress::draw() {
    constexpr int kBarWidth = 28;
    const int filled = total_ > 0 ? kBarWidth * done_ / total_ : kBarWidth;
    // \r redraws in place; \033[K clears what a longer previous line left.
    *out_ << "\r" << label_ << " [" << std::string(std::size_t(filled), '#')
          << std::string(std::size_t(kBarWidth - filled), '-') << "] " << status_text() << "\033[K"
          << std::flush;
}

void Progress::advance(int items) {
    done_ = std::min(total_, done_ + std::max(0, items));
    if (terminal_) {
        draw();
        return;
    }
    const double now = elapsed_seconds();
    if (done_ < total_ && last_plain_line_ >= 0 && now - last_plain_line_ < plain_interval_seconds_)
        return;
    last_plain_line_ = now;
    *out_ << label_ << ": " << status_text() << "\n" << std::flush;
}

void Progress::note(const std::string& line) {
    if (terminal_) {
        *out_ << "\r\033[K" << line << "\n";
        if (!finished_) draw();
    } else {
        *out_ << line << "\n" << std::flush;
    }
}

void Progress::finish() {
    if (finished_) return;
    finished_ = true;
    if (terminal_) *out_ << "\n" << std::flush;
}

}  // namespace sunlapse
