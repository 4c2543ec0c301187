#include "track_builder.hpp"

#include <algorithm>
#include <cmath>

#include "orate/speech/phonemes.hpp"

namespace orate::speech::detail {

void TrackBuilder::push(std::vector<std::string_view> symbols, Seconds start, int token,
                        int stress) {
  Segment segment{{}, std::clamp(start, 0.0, duration_), token, stress};
  for (auto s : symbols) segment.symbols.emplace_back(s);
  if (segment.symbols.empty()) segment.token = -1;
  segments_.push_back(std::move(segment));
}

namespace {

struct Flat {
  Phoneme phoneme;
  Seconds start;
  Seconds end;
  int token;
};

// Gives the phonemes of a run attached to `first` but spanning tokens first..last their own
// tokens, by the engine's phoneme counts for each (proportionally when they disagree).
void split_run(std::vector<Flat*>& run, int first, int last,
               const std::vector<std::vector<std::string_view>>& expected) {
  std::vector<double> weight;
  double total = 0.0;
  for (int t = first; t <= last; ++t) {
    double w = t < static_cast<int>(expected.size()) ? static_cast<double>(expected[t].size()) : 0;
    weight.push_back(std::max(w, 1.0));
    total += weight.back();
  }
  const double n = static_cast<double>(run.size());
  double cumulative = 0.0;
  std::size_t index = 0;
  for (int t = first; t <= last; ++t) {
    cumulative += weight[t - first];
    auto stop = static_cast<std::size_t>(std::lround(cumulative / total * n));
    if (t == last) stop = run.size();
    for (; index < stop; ++index) run[index]->token = t;
  }
}

}  // namespace

SpeechTrack TrackBuilder::finish(std::string language, const std::vector<text::Token>& tokens,
                                 const std::vector<std::vector<std::string_view>>& expected,
                                 const std::vector<std::vector<int>>& stresses) {
  std::stable_sort(segments_.begin(), segments_.end(),
                   [](const Segment& a, const Segment& b) { return a.start < b.start; });
  // Flatten into one phoneme per symbol, contiguous from 0 to the duration.
  std::vector<Flat> flat;
  auto add = [&](std::string symbol, Seconds start, Seconds end, int token, int stress) {
    if (end <= start) return;
    if (symbol == kSilence && !flat.empty() && flat.back().phoneme.symbol == kSilence &&
        flat.back().end >= start) {
      flat.back().end = end;
      return;
    }
    flat.push_back({{std::move(symbol), stress, -1}, start, end, token});
  };
  Seconds cursor = 0.0;
  for (std::size_t i = 0; i < segments_.size(); ++i) {
    const auto& segment = segments_[i];
    Seconds end = i + 1 < segments_.size() ? segments_[i + 1].start : duration_;
    if (segment.start > cursor) add(std::string(kSilence), cursor, segment.start, -1, -1);
    if (segment.symbols.empty()) {
      add(std::string(kSilence), segment.start, end, -1, -1);
    } else {
      double step = (end - segment.start) / static_cast<double>(segment.symbols.size());
      for (std::size_t k = 0; k < segment.symbols.size(); ++k) {
        add(segment.symbols[k], segment.start + step * static_cast<double>(k),
            segment.start + step * static_cast<double>(k + 1), segment.token, segment.stress);
      }
    }
    cursor = std::max(cursor, end);
  }
  if (cursor < duration_) add(std::string(kSilence), cursor, duration_, -1, -1);

  // Runs attached to token t followed by tokens the engine never named: split them.
  const int token_count = static_cast<int>(tokens.size());
  for (std::size_t i = 0; i < flat.size();) {
    if (flat[i].token < 0) {
      ++i;
      continue;
    }
    int t = flat[i].token;
    std::vector<Flat*> run;
    std::size_t j = i;
    for (; j < flat.size() && (flat[j].token == t || flat[j].token < 0); ++j) {
      if (flat[j].token == t) run.push_back(&flat[j]);
    }
    int next = j < flat.size() ? flat[j].token : token_count;
    if (next > t + 1) split_run(run, t, next - 1, expected);
    i = j;
  }

  // Stress: where the timed stream has none, take it from the engine's phonemiser when the
  // token's phonemes match it one to one.
  std::vector<std::vector<Flat*>> by_token(tokens.size());
  for (auto& f : flat) {
    if (f.token >= 0 && f.token < token_count) by_token[f.token].push_back(&f);
  }
  for (int t = 0; t < token_count && t < static_cast<int>(expected.size()); ++t) {
    const auto& mine = by_token[t];
    if (mine.size() != expected[t].size()) continue;
    for (std::size_t k = 0; k < mine.size(); ++k) {
      auto& phoneme = mine[k]->phoneme;
      if (phoneme.stress >= 0 || phoneme.symbol != expected[t][k]) continue;
      // The phonemiser marks stressed syllables only: an unmarked vowel is unstressed.
      bool vowel = find_phoneme(phoneme.symbol)->phoneme_class == PhonemeClass::vowel;
      phoneme.stress = stresses[t][k] >= 0 ? stresses[t][k] : (vowel ? 0 : -1);
    }
  }

  SpeechTrack track;
  track.language = std::move(language);
  std::vector<int> word_of_token(tokens.size(), -1);
  for (auto& f : flat) {
    if (f.token >= 0 && f.token < token_count) {
      if (word_of_token[f.token] < 0) {
        word_of_token[f.token] = static_cast<int>(track.words.size());
        const auto& token = tokens[f.token];
        track.words.push_back({{token.text, token.begin, token.end}, f.start, f.end});
      }
      f.phoneme.word = word_of_token[f.token];
      track.words.back().end = f.end;
    } else if (f.phoneme.symbol != kSilence) {
      f.phoneme.word = -1;
    }
    track.phonemes.push_back({std::move(f.phoneme), f.start, f.end});
  }
  return track;
}

}  // namespace orate::speech::detail
