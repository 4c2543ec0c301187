// An utterance cut into the pieces the live server animates one after another (each is
// synthesised or analysed, animated and streamed while the next is prepared): text at sentence
// and clause ends, arriving speech at its pauses.
//
//   auto pieces = orate::server::split_utterance("Hello there. I have *three* ideas!", true);
//   // {"Hello there.", "I have *three* ideas!"}
//
// Pieces end at sentence ends (. ! ? and their full-width forms, followed by a space or the end);
// a sentence longer than max_words words is also cut after a comma, semicolon or colon that
// leaves at least min_words words on each side. With markup nothing is cut inside [..], <..>, an
// <emphasis> element or a *..* span; an [emotion:..] is repeated at the start of every piece it
// spans (to its [/emotion], or unclosed to its sentence's end), so each piece parses alone. Pieces without a letter or digit
// outside markup are merged into the piece before (or after) them. The concatenation of the
// pieces, less the repeated emotion tags and the whitespace between pieces, is the text.
#pragma once

#include <optional>
#include <span>
#include <string>
#include <string_view>
#include <vector>

namespace orate::server {

struct SplitOptions {
  int max_words = 20;  // a longer sentence is cut at clause punctuation
  int min_words = 4;   // words each side of such a cut at least
};

std::vector<std::string> split_utterance(std::string_view text, bool markup,
                                         const SplitOptions& options = {});

// Where speech that is still arriving can be cut into a piece: inside the first pause that has
// lasted min_pause_seconds (every 20 ms window's RMS below max(kSilenceFloor, kSilenceFraction x
// the 90th percentile of the windows' RMS since `from`)) and starts at least min_speech_seconds
// after `from`, half of min_pause_seconds into it. nullopt when there is none yet. `from` and
// the result are sample indices.
//
//   std::size_t done = 0;
//   while (auto cut = orate::server::find_pause_cut(samples, 16000, done)) {
//     animate(samples, done, *cut);
//     done = *cut;
//   }
struct PauseCutOptions {
  double min_speech_seconds = 1.0;
  double min_pause_seconds = 0.25;
};
inline constexpr float kSilenceFloor = 0.003f;
inline constexpr float kSilenceFraction = 0.1f;

std::optional<std::size_t> find_pause_cut(std::span<const float> samples, int sample_rate,
                                          std::size_t from, const PauseCutOptions& options = {});

// The same search over speech that arrives in chunks, each sample read once: append() what
// arrives, find() the cut in the speech kept (as find_pause_cut from 0), drop() the samples cut
// off before it. A session's network thread runs it at every chunk, so it must not rescan
// two minutes of speech without a pause each time.
//
//   PauseFinder finder(16000);
//   finder.append(chunk);
//   while (auto cut = finder.find()) { animate(kept, 0, *cut); erase(kept, *cut); finder.drop(*cut); }
class PauseFinder {
 public:
  explicit PauseFinder(int sample_rate, const PauseCutOptions& options = {});
  void append(std::span<const float> samples);
  std::optional<std::size_t> find() const;
  // Forgets the first `samples`: a cut find() returned (a whole number of windows).
  void drop(std::size_t samples);

 private:
  std::size_t window_;  // samples per 20 ms window; 0 for a rate that is not positive
  int sample_rate_;
  PauseCutOptions options_;
  std::vector<float> rms_;  // each whole window's RMS
  double partial_sum_ = 0.0;
  std::size_t partial_count_ = 0;  // samples of the window not yet whole
};

}  // namespace orate::server
