// The live server's pause search on speech without a pause, for docs/benchmarks.md: per 100 ms
// chunk of client audio, the time of searching all the speech not yet cut (find_pause_cut over
// the buffer, as the server did) against server::PauseFinder, which reads each sample once.
//
//   pause_cut_bench [--seconds 120] [--rate 16000]
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <numbers>
#include <string>
#include <vector>

#include "orate/server/phrases.hpp"

using namespace orate::server;

int main(int argc, char** argv) {
  double seconds = 120;
  int rate = 16000;
  for (int i = 1; i + 1 < argc; i += 2) {
    const std::string arg = argv[i];
    if (arg == "--seconds")
      seconds = std::atof(argv[i + 1]);
    else if (arg == "--rate")
      rate = std::atoi(argv[i + 1]);
  }
  if (!(seconds >= 1 && seconds <= 600) || rate < 8000 || rate > 48000) {
    std::fprintf(stderr, "pause_cut_bench: --seconds in [1, 600], --rate in [8000, 48000]\n");
    return 2;
  }
  // A tone: speech that never pauses, so nothing is ever cut and the buffer only grows.
  std::vector<float> speech(static_cast<std::size_t>(seconds * rate));
  for (std::size_t i = 0; i < speech.size(); ++i)
    speech[i] = 0.4f * static_cast<float>(std::sin(2 * std::numbers::pi * 220.0 *
                                                   static_cast<double>(i) / rate));
  const auto chunk = static_cast<std::size_t>(rate / 10);
  const std::span<const float> all(speech);
  using Clock = std::chrono::steady_clock;
  int cuts = 0;
  double rescan = 0, rescan_last = 0;
  for (std::size_t end = chunk; end <= speech.size(); end += chunk) {
    const auto t0 = Clock::now();
    cuts += find_pause_cut(all.first(end), rate, 0).has_value();
    rescan_last = std::chrono::duration<double>(Clock::now() - t0).count();
    rescan += rescan_last;
  }
  PauseFinder finder(rate);
  double incremental = 0, incremental_last = 0;
  for (std::size_t at = 0; at + chunk <= speech.size(); at += chunk) {
    const auto t0 = Clock::now();
    finder.append(all.subspan(at, chunk));
    cuts += finder.find().has_value();
    incremental_last = std::chrono::duration<double>(Clock::now() - t0).count();
    incremental += incremental_last;
  }
  const double chunks = static_cast<double>(speech.size() / chunk);
  std::printf("| search | mean ms per chunk | last chunk ms |\n|---|---|---|\n");
  std::printf("| find_pause_cut over the buffer | %.3f | %.3f |\n", 1e3 * rescan / chunks,
              1e3 * rescan_last);
  std::printf("| PauseFinder | %.4f | %.4f |\n", 1e3 * incremental / chunks, 1e3 * incremental_last);
  std::printf("\n%.0f s at %d Hz in 100 ms chunks; %d cuts (none expected).\n", seconds, rate, cuts);
  return cuts == 0 ? 0 : 1;
}
