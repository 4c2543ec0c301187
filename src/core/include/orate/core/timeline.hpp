// Time and timeline types shared by every stage.
//
//   orate::Timeline<Phoneme> phonemes;
//   phonemes.push_back({{"B", ...}, 0.10, 0.17});
//   for (const auto& p : phonemes) use(p.value, p.start, p.end);
//
// Times are seconds from the start of the utterance (double: exact enough for hours of audio at
// sample resolution).
#pragma once

#include <algorithm>
#include <vector>

namespace orate {

using Seconds = double;

struct TimeSpan {
  Seconds start = 0.0;
  Seconds end = 0.0;
  Seconds duration() const { return end - start; }
  bool contains(Seconds t) const { return t >= start && t < end; }
};

template <typename T>
struct Timed {
  T value{};
  Seconds start = 0.0;
  Seconds end = 0.0;
  TimeSpan span() const { return {start, end}; }
  Seconds duration() const { return end - start; }
};

template <typename T>
using Timeline = std::vector<Timed<T>>;

// Index of the item whose span contains t, or -1. Assumes items sorted by start.
template <typename T>
long find_at(const Timeline<T>& timeline, Seconds t) {
  auto it = std::upper_bound(timeline.begin(), timeline.end(), t,
                             [](Seconds x, const Timed<T>& item) { return x < item.start; });
  if (it == timeline.begin()) return -1;
  --it;
  return t < it->end ? static_cast<long>(it - timeline.begin()) : -1;
}

}  // namespace orate
