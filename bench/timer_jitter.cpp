// The machine's own timing jitter, the floor under the live server's frame timing: a thread
// that sleeps until each frame time at 30 fps for 60 s (nothing else running in this process)
// and counts how late it wakes. With --work, each wake-up also runs a fixed piece of arithmetic
// (about 0.5 ms here) and times it: a run that takes tens of milliseconds is the machine stopping
// the thread, as a frame's send in the server can be stopped. Prints Markdown rows.
//
//   build/bench/timer_jitter [--seconds 60] [--work]
#include <algorithm>
#include <chrono>
#include <cstdio>
#include <cstring>
#include <string>
#include <thread>
#include <vector>

namespace {

using Clock = std::chrono::steady_clock;

double ms_since(Clock::time_point t) {
  return std::chrono::duration<double, std::milli>(Clock::now() - t).count();
}

// A fixed amount of arithmetic the compiler cannot drop; returns how long it took (ms).
double fixed_work() {
  const Clock::time_point t = Clock::now();
  volatile double sink = 0.0;
  for (int i = 0; i < 200000; ++i) sink = sink + i * 0.5;
  return ms_since(t);
}

// One Markdown row: the count, the median, the 99th percentile, the worst and how many are over
// 5, 20 and 50 ms.
void print_row(const char* what, std::vector<double> ms) {
  std::sort(ms.begin(), ms.end());
  auto over = [&](double limit) { return std::count_if(ms.begin(), ms.end(), [&](double v) { return v > limit; }); };
  std::printf("| %s | %zu | %.2f | %.2f | %.1f | %td | %td | %td |\n", what, ms.size(), ms[ms.size() / 2],
              ms[ms.size() * 99 / 100], ms.back(), over(5), over(20), over(50));
}

}  // namespace

int main(int argc, char** argv) {
  double seconds = 60.0;
  bool work = false;
  for (int i = 1; i < argc; ++i) {
    if (std::strcmp(argv[i], "--work") == 0) work = true;
    if (std::strcmp(argv[i], "--seconds") == 0 && i + 1 < argc) seconds = std::stod(argv[++i]);
  }
  constexpr double kFps = 30.0;
  const auto frames = static_cast<int>(seconds * kFps);
  std::vector<double> late_ms, work_ms;
  const Clock::time_point start = Clock::now();
  for (int i = 1; i <= frames; ++i) {
    const Clock::time_point due =
        start + std::chrono::microseconds(static_cast<long long>(i * 1e6 / kFps));
    std::this_thread::sleep_until(due);
    late_ms.push_back(ms_since(due));
    if (work) work_ms.push_back(fixed_work());
  }
  std::printf("| what | count | p50 ms | p99 ms | worst ms | over 5 ms | over 20 ms | over 50 ms |\n");
  std::printf("|---|---|---|---|---|---|---|---|\n");
  print_row("wake-up lateness", late_ms);
  if (work) print_row("fixed work's duration", work_ms);
}
