// ewa-warp's progress reports (progress.hpp).
#include "progress.hpp"

#include <unistd.h>

#include <cstdio>
#include <opencv2/core.hpp>

#include "image_io.hpp"

namespace ewa_cli {

namespace {

// A terminal's bar is redrawn at most this often; a log gets a line this often.
constexpr double kBarSeconds = 0.1;
constexpr double kLineSeconds = 5.0;
constexpr int kBarWidth = 30;

double seconds(std::chrono::steady_clock::duration d) {
    return std::chrono::duration<double>(d).count();
}

}  // namespace

Progress::Progress(std::string unit, long long total, bool quiet)
    : err_(toolStderr()),
      unit_(std::move(unit)),
      total_(total),
      quiet_(quiet),
      tty_(::isatty(::fileno(err_)) == 1),
      start_(Clock::now()),
      last_(start_) {}

Progress::~Progress() {
    if (bar_shown_ && !finished_) std::fputs("\n", err_);
}

std::string Progress::status() const {
    const double elapsed = seconds(Clock::now() - start_);
    const double rate = elapsed > 0 ? done_ / elapsed : 0;
    std::string s = total_ > 0 ? cv::format("%lld/%lld %s", done_, total_, unit_.c_str())
                               : cv::format("%lld %s", done_, unit_.c_str());
    s += cv::format(", %.1f %s/s", rate, unit_.c_str());
    if (total_ > 0 && rate > 0 && done_ < total_) {
        s += cv::format(", %.0f s left", (total_ - done_) / rate);
    }
    return s;
}

void Progress::report(bool final) {
    if (quiet_) return;
    if (tty_) {
        std::string bar;
        if (total_ > 0) {
            const int filled = static_cast<int>(kBarWidth * done_ / total_);
            bar = "[" + std::string(filled, '#') + std::string(kBarWidth - filled, '.') + "] ";
        }
        std::fprintf(err_, "\r\033[K%s%s%s", bar.c_str(), status().c_str(), final ? "\n" : "");
        bar_shown_ = !final;
    } else if (final) {
        std::fprintf(err_, "ewa-warp: %lld %s in %.1f s (%.1f %s/s)\n", done_, unit_.c_str(),
                     seconds(Clock::now() - start_),
                     done_ / std::max(1e-9, seconds(Clock::now() - start_)), unit_.c_str());
    } else {
        std::fprintf(err_, "ewa-warp: %s\n", status().c_str());
    }
    std::fflush(err_);
}

void Progress::step() { update(done_ + 1); }

void Progress::update(long long done) {
    done_ = done;
    const double since = seconds(Clock::now() - last_);
    if (since >= (tty_ ? kBarSeconds : kLineSeconds)) {
        last_ = Clock::now();
        report(false);
    }
}

void Progress::message(const std::string& line) {
    if (tty_ && bar_shown_) std::fputs("\r\033[K", err_);
    std::fprintf(err_, "%s\n", line.c_str());
    if (tty_ && bar_shown_ && !quiet_) report(false);
    std::fflush(err_);
}

void Progress::finish() {
    if (finished_) return;
    finished_ = true;
    report(true);
}

}  // namespace ewa_cli
