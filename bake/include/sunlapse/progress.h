// Progress of a long job counted in items (frames rendered, frames imported):
// on a terminal a redrawn bar with items done/total, items per minute and an
// ETA; otherwise (logs, CI) one plain line per step, so a log file reads well.
#pragma once

#include <chrono>
#include <iosfwd>
#include <optional>
#include <string>

namespace sunlapse {

class Progress {
  public:
    // label names the work ("bake", "import"); total is the number of items.
    // terminal: draw a bar; when unset, whether stderr is a terminal.
    Progress(std::string label, int total, std::optional<bool> terminal = std::nullopt);
    // Writes to `out` instead of stderr (tests).
    Progress(std::string label, int total, std::ostream& out, bool terminal);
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

    // The text of the current state (without bar): "3/12, 2.5 per minute, ETA 3m 36s".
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
    std::chrono::steady_clock::time_point start_;
};

// "45s", "3m 05s", "2h 10m".
std::string format_duration(double seconds);

}  // namespace sunlapse
