// Progress bars and lines; see progress.hpp.
#include "orate/core/progress.hpp"

#include <fmt/format.h>
#include <unistd.h>

#include <algorithm>
#include <cmath>

namespace orate {

std::string format_duration(double seconds) {
  const long total = std::lround(std::max(0.0, seconds));
  if (total >= 3600) return fmt::format("{}:{:02}:{:02}", total / 3600, total / 60 % 60, total % 60);
  return fmt::format("{}:{:02}", total / 60, total % 60);
}

Progress::Progress(std::string label, long total, std::string unit, Mode mode, std::FILE* out)
    : label_(std::move(label)),
      unit_(std::move(unit)),
      total_(std::max(0L, total)),
      mode_(mode),
      out_(out),
      start_(std::chrono::steady_clock::now()),
      last_draw_(start_) {
  if (mode_ == Mode::automatic) mode_ = isatty(fileno(out_)) ? Mode::bar : Mode::lines;
}

Progress::~Progress() {
  // An unfinished bar (the job failed) ends its line so the error that follows starts clean.
  if (mode_ == Mode::bar && drawn_ && !finished_) std::fputc('\n', out_);
}

void Progress::update(long done) {
  done_ = std::clamp(done, 0L, total_);
  if (mode_ == Mode::off || finished_) return;
  const auto now = std::chrono::steady_clock::now();
  if (mode_ == Mode::bar) {
    if (drawn_ && now - last_draw_ < std::chrono::milliseconds(100)) return;
  } else {
    if (total_ == 0) return;
    const int step = static_cast<int>(10 * done_ / total_);
    if (step == last_step_ || step == 0 || done_ == total_) return;  // finish() prints 100%
    last_step_ = step;
  }
  last_draw_ = now;
  draw(done_, false);
}

void Progress::finish() {
  if (finished_) return;
  if (mode_ != Mode::off) draw(total_, true);
  finished_ = true;
}

void Progress::draw(long done, bool final) {
  const double elapsed =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - start_).count();
  const double rate = elapsed > 0.0 ? static_cast<double>(done) / elapsed : 0.0;
  const double share = total_ > 0 ? static_cast<double>(done) / static_cast<double>(total_) : 1.0;
  std::string tail;
  if (final)
    tail = fmt::format("{} {} in {}, {:.1f} {}/s", done, unit_, format_duration(elapsed), rate, unit_);
  else
    tail = fmt::format("{}/{} {}, {:.1f} {}/s, ETA {}", done, total_, unit_, rate, unit_,
                       rate > 0.0 ? format_duration(static_cast<double>(total_ - done) / rate) : "?");
  if (mode_ == Mode::bar) {
    constexpr int kWidth = 28;
    const int filled = static_cast<int>(std::lround(share * kWidth));
    std::fprintf(out_, "\r%s [%s%s] %3d%% %s\033[K%s", label_.c_str(),
                 std::string(static_cast<std::size_t>(filled), '#').c_str(),
                 std::string(static_cast<std::size_t>(kWidth - filled), '.').c_str(),
                 static_cast<int>(std::lround(share * 100)), tail.c_str(), final ? "\n" : "");
  } else {
    std::fprintf(out_, "%s: %3d%% %s\n", label_.c_str(), static_cast<int>(std::lround(share * 100)),
                 tail.c_str());
  }
  std::fflush(out_);
  drawn_ = true;
}

}  // namespace orate
