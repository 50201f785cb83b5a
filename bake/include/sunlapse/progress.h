// Progress of a long job counted in items (frames rendered, frames imported):
// on a terminal a redrawn bar with items done/total, the rate and an ETA;
// otherwise (logs, CI, the Blender add-on reading the bake's stderr) plain
// lines: the first step, then at most one every `plain_interval_seconds`
// (kPlainLineSeconds by default), and the last, so a log file reads well
// whether a step takes a minute (a frame at 800 x 600) or a millisecond (the
// import's per-frame verification).
#pragma once

#include <chrono>
#include <iosfwd>
#include <optional>
#include <string>

namespace sunlapse {

// The least time between two plain lines (a step that ends the work is
// always written): a bake of seconds a frame still gets a line a frame,
// and a stage of a hundred steps a second gets a line every 2 s.
inline constexpr double kPlainLineSeconds = 2.0;

class Progress {
  public:
    // label names the work ("bake", "import"); total is the number of items.
    // terminal: draw a bar; when unset, whether stderr is a terminal.
    Progress(std::string label, int total, std::optional<bool> terminal = std::nullopt);
    // Writes to `out` instead of stderr (tests).
    Progress(std::string label, int total, std::ostream& out, bool terminal,
             double plain_interval_seconds = kPlainLineSeconds);
    ~Progress();
    Progress(const Progress&) = delete;
    Progress& operator=(const Progress&) = delete;

    void advance(int items = 1);
    // A message that should not be drawn over by the bar.
    void note(const std::string& line);
    // Ends the bar's line (idempotent; the destructor calls it).
    void finish();

    int done() const { return done_; }
    int total() const { return total_; }
    // Items per minute since the start; 0 until the first item is done.
    double items_per_minute() const;
    // Seconds left at the current rate; negative when unknown.
    double eta_seconds() const;

    // The text of the current state (without bar): "3/12, 2.5 per minute, ETA 3m 36s";
    // at 10 items a second or more the rate is per second ("209/209, 77.4 per second").
    std::string status_text() const;

  private:
    void draw();
    double elapsed_seconds() const;

    std::string label_;
    int total_ = 0;
    int done_ = 0;
    std::ostream* out_;
    bool terminal_ = false;
    bool finished_ = false;
    double plain_interval_seconds_ = kPlainLineSeconds;
    double last_plain_line_ = -1;  // elapsed seconds at the last plain line; -1: none yet
    std::chrono::steady_clock::time_point start_;
};

// "45s", "3m 05s", "2h 10m".
std::string format_duration(double seconds);
// A rate of items per minute as a person reads it: "2.5 per minute", "600 per
// minute", "77.4 per second", "1250 per second" (never an exponent).
std::string format_rate(double items_per_minute);

}  // namespace sunlapse
