// Progress of long work on stderr: a bar with the rate and the time left on a terminal, one
// line every few seconds otherwise, nothing when quiet.
#pragma once

#include <chrono>
#include <cstdio>
#include <string>

namespace ewa_cli {

class Progress {
  public:
    // unit: what is counted ("files", "frames"); total 0 when unknown (a stream).
    Progress(std::string unit, long long total, bool quiet);
    ~Progress();

    // One more item done (failed or not).
    void step();
    // `done` items done in all (a count that jumps: rows of a band).
    void update(long long done);
    // A line of its own (an item's error), printed without breaking the bar.
    void message(const std::string& line);
    // The last report: what was done, in how long, at what rate.
    void finish();

  private:
    using Clock = std::chrono::steady_clock;
    void report(bool final);
    std::string status() const;

    FILE* err_;
    std::string unit_;
    long long total_, done_ = 0;
    bool quiet_, tty_, finished_ = false, bar_shown_ = false;
    Clock::time_point start_, last_;
};

}  // namespace ewa_cli
