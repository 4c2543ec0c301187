// Progress of a long job on stderr: a bar with rate and ETA redrawn in place on a terminal, a
// plain line every 10% otherwise (logs, CI), nothing when quiet.
//
//   orate::Progress progress("render", frames, "frames", orate::Progress::Mode::automatic);
//   for (long f = 0; f < frames; ++f) { work(f); progress.update(f + 1); }
//   progress.finish();   // the last line: total, time taken, average rate
#pragma once

#include <chrono>
#include <cstdio>
#include <string>

namespace orate {

class Progress {
 public:
  enum class Mode { automatic, bar, lines, off };  // automatic: bar on a terminal, else lines

  Progress(std::string label, long total, std::string unit, Mode mode, std::FILE* out = stderr);
  // Redraws at most ten times a second (a bar) or at each 10% step (lines).
  void update(long done);
  // Prints the final line once; the destructor does not, so an error leaves the bar where it was
  // and the error message starts on a new line.
  void finish();
  ~Progress();

 private:
  void draw(long done, bool final);

  std::string label_, unit_;
  long total_;
  Mode mode_;
  std::FILE* out_;
  std::chrono::steady_clock::time_point start_, last_draw_;
  int last_step_ = -1;
  long done_ = 0;
  bool drawn_ = false, finished_ = false;
};

// "1:05" or "1:02:05".
std::string format_duration(double seconds);

}  // namespace orate
