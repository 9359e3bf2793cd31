#pragma once
/// @file
/// Progress of long work in the tools and the plant (renders, exports, whole runs): a
/// percentage, the elapsed time and an estimate of the time left, on stderr. On a terminal one
/// line is rewritten at most five times a second; in a log or a pipe (CI) a plain line is
/// printed at each tenth of the work, so that a log shows progress without a flood. Header
/// only. The wall clock is used for these figures only; never for control or physics.
#include <unistd.h>

#include <chrono>
#include <cmath>
#include <cstdio>
#include <string>

namespace uvms::progress {

enum class Mode { kNone, kTerminal, kLines };

/// kTerminal if stderr is a terminal, else kLines.
inline Mode AutoMode() { return isatty(STDERR_FILENO) ? Mode::kTerminal : Mode::kLines; }

/// Parses "auto", "terminal", "lines" or "none"; false for anything else.
inline bool ParseMode(const std::string& s, Mode* mode) {
  if (s == "auto") *mode = AutoMode();
  else if (s == "terminal") *mode = Mode::kTerminal;
  else if (s == "lines") *mode = Mode::kLines;
  else if (s == "none") *mode = Mode::kNone;
  else return false;
  return true;
}

class Progress {
 public:
  /// `name` starts every line ("uvms_render"); `total` is the amount of work in `unit`s.
  Progress(std::string name, double total, std::string unit, Mode mode)
      : name_(std::move(name)), unit_(std::move(unit)), total_(total), mode_(mode),
        start_(std::chrono::steady_clock::now()), last_(start_) {}

  /// `done` of the total so far; `extra` is appended to the line (", 21.3 frames/s").
  void Update(double done, const std::string& extra = "") {
    if (mode_ == Mode::kNone || !(total_ > 0)) return;
    const auto now = std::chrono::steady_clock::now();
    if (mode_ == Mode::kTerminal) {
      if (std::chrono::duration<double>(now - last_).count() < 0.2) return;
      last_ = now;
      std::fprintf(stderr, "\r%s   ", Text(done, extra).c_str());
      std::fflush(stderr);
    } else {
      const int tenth = static_cast<int>(std::floor(10.0 * done / total_));
      if (tenth <= last_tenth_ || tenth >= 10) return;
      last_tenth_ = tenth;
      std::fprintf(stderr, "%s\n", Text(done, extra).c_str());
      std::fflush(stderr);
    }
  }

  /// The work is done: the 100% line (ends the rewritten line on a terminal).
  void Done(const std::string& extra = "") {
    if (mode_ == Mode::kNone) return;
    std::fprintf(stderr, "%s%s\n", mode_ == Mode::kTerminal ? "\r" : "",
                 Text(total_, extra).c_str());
    std::fflush(stderr);
  }

  double Elapsed() const {
    return std::chrono::duration<double>(std::chrono::steady_clock::now() - start_).count();
  }

 private:
  std::string Text(double done, const std::string& extra) const {
    const double frac = total_ > 0 ? std::fmin(done / total_, 1.0) : 1.0;
    const double elapsed = Elapsed();
    char eta[32] = "-";
    if (frac > 0 && frac < 1) std::snprintf(eta, sizeof(eta), "%.0f s", elapsed * (1 - frac) / frac);
    if (frac >= 1) std::snprintf(eta, sizeof(eta), "0 s");
    char buf[320];
    std::snprintf(buf, sizeof(buf), "%s: %3.0f%% (%.6g of %.6g %s), %.0f s elapsed, ETA %s%s",
                  name_.c_str(), 100.0 * frac, done, total_, unit_.c_str(), elapsed, eta,
                  extra.c_str());
    return buf;
  }

  std::string name_, unit_;
  double total_;
  Mode mode_;
  std::chrono::steady_clock::time_point start_, last_;
  int last_tenth_ = -1;
};

}  // namespace uvms::progress
