// The machine's own wake-up jitter, the floor under the live server's frame timing: a thread
// that sleeps until each frame time at 30 fps for 60 s (nothing else running in this process)
// and counts how late it wakes. Prints one Markdown row.
//
//   build/bench/timer_jitter [--seconds 60]
#include <algorithm>
#include <chrono>
#include <cstdio>
#include <cstring>
#include <string>
#include <thread>
#include <vector>

int main(int argc, char** argv) {
  double seconds = 60.0;
  for (int i = 1; i + 1 < argc; ++i)
    if (std::strcmp(argv[i], "--seconds") == 0) seconds = std::stod(argv[i + 1]);
  using Clock = std::chrono::steady_clock;
  constexpr double kFps = 30.0;
  const auto frames = static_cast<int>(seconds * kFps);
  std::vector<double> late_ms;
  const Clock::time_point start = Clock::now();
  for (int i = 1; i <= frames; ++i) {
    const Clock::time_point due =
        start + std::chrono::microseconds(static_cast<long long>(i * 1e6 / kFps));
    std::this_thread::sleep_until(due);
    late_ms.push_back(std::chrono::duration<double, std::milli>(Clock::now() - due).count());
  }
  auto over = [&](double ms) { return std::count_if(late_ms.begin(), late_ms.end(), [&](double l) { return l > ms; }); };
  std::sort(late_ms.begin(), late_ms.end());
  std::printf("| wake-ups | p50 ms | p99 ms | worst ms | over 5 ms | over 20 ms | over 50 ms |\n");
  std::printf("|---|---|---|---|---|---|---|\n");
  std::printf("| %d | %.2f | %.2f | %.1f | %td | %td | %td |\n", frames, late_ms[late_ms.size() / 2],
              late_ms[late_ms.size() * 99 / 100], late_ms.back(), over(5), over(20), over(50));
}
