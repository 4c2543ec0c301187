#include "orate/speech/align.hpp"

#include <algorithm>
#include <cmath>
#include <numeric>

#include "dtw.hpp"
#include "orate/audio/features.hpp"
#include "orate/core/error.hpp"
#include "orate/core/log.hpp"
#include "orate/speech/phonemes.hpp"
#include "orate/speech/tts.hpp"
#include "orate/text/tokenize.hpp"
#include "pocketsphinx.hpp"

namespace orate::speech {

namespace {

// Features for warping: 100 frames per second, log-mel energies normalised per utterance
// (mean and variance per band), which removes most of the speaker and channel. Log-mel kept
// matched and mismatched transcripts further apart than MFCC did (docs/alignment.md).
constexpr double kWarpFps = 100.0;

detail::FeatureMatrix warp_features(const audio::AudioBuffer& audio) {
  audio::FeatureOptions options;
  options.fps = kWarpFps;
  auto f = audio::extract_features(audio, options);
  detail::FeatureMatrix matrix;
  matrix.frames = f.frame_count;
  matrix.dim = f.n_mels;
  matrix.values = std::move(f.log_mel);
  for (int k = 0; k < matrix.dim; ++k) {
    double mean = 0.0, square = 0.0;
    for (int i = 0; i < matrix.frames; ++i) mean += matrix.row(i)[k];
    mean /= std::max(matrix.frames, 1);
    for (int i = 0; i < matrix.frames; ++i) square += std::pow(matrix.row(i)[k] - mean, 2);
    double stddev = std::sqrt(square / std::max(matrix.frames, 1)) + 1e-5;
    for (int i = 0; i < matrix.frames; ++i) {
      float& v = matrix.values[static_cast<std::size_t>(i) * matrix.dim + k];
      v = static_cast<float>((v - mean) / stddev);
    }
  }
  return matrix;
}

// Confidence in [0, 1] from the warp's mean partner rank (dtw.hpp): 1 at or below kMatchedRank,
// 0 at or above kUnrelatedRank. Measured (docs/alignment.md): right transcripts 0.05-0.13 over
// espeak, flite and neural TTS voices; wrong ones 0.21-0.32.
constexpr double kMatchedRank = 0.10;
constexpr double kUnrelatedRank = 0.22;
constexpr int kRankSamples = 400;

double time_through(const detail::WarpPath& path, Seconds reference_time) {
  const auto& map = path.query_of_reference;
  double x = reference_time * kWarpFps;
  if (x <= 0) return map.front() / kWarpFps;
  std::size_t i = static_cast<std::size_t>(x);
  if (i + 1 >= map.size()) return map.back() / kWarpFps;
  double frac = x - static_cast<double>(i);
  return (map[i] * (1 - frac) + map[i + 1] * frac) / kWarpFps;
}

// Audio of very different length from the synthetic rendering warps badly; re-render at a
// speaking rate that brings the two close.
SpeechTrack render_like(const audio::AudioBuffer& audio, std::string_view transcript,
                        const std::string& language) {
  TtsOptions tts;
  tts.language = language;
  auto synthetic = synthesize(transcript, tts);
  double ratio = synthetic.audio.duration() / std::max(audio.duration(), 1e-3);
  if (ratio < 0.8 || ratio > 1.25) {
    tts.rate_wpm = std::clamp(static_cast<int>(std::lround(175 * ratio)), 80, 450);
    synthetic = synthesize(transcript, tts);
  }
  return synthetic;
}

struct Warp {
  SpeechTrack synthetic;
  detail::WarpPath path;
  double confidence = 0.0;
};

Warp warp_to(const audio::AudioBuffer& audio, std::string_view transcript,
             const std::string& language) {
  Warp warp{render_like(audio, transcript, language), {}};
  auto reference = warp_features(warp.synthetic.audio);
  auto query = warp_features(audio);
  // A quarter of the length, between 1 s and 20 s: wide enough for pauses the synthetic
  // rendering lacks, narrow enough to bound memory (frames x band bytes).
  int radius = static_cast<int>(
      std::clamp(0.25 * std::max(reference.frames, query.frames), 1.0 * kWarpFps, 20.0 * kWarpFps));
  warp.path = detail::dtw(reference, query, radius);
  double rank = detail::mean_partner_rank(reference, query, warp.path, kRankSamples);
  warp.confidence = std::clamp((kUnrelatedRank - rank) / (kUnrelatedRank - kMatchedRank), 0.0, 1.0);
  log::info("warp: mean partner rank {:.3f}, confidence {:.2f}", rank, warp.confidence);
  return warp;
}

SpeechTrack carry_through(const Warp& warp, const audio::AudioBuffer& audio) {
  SpeechTrack track = warp.synthetic;
  track.audio = audio;
  const Seconds duration = audio.duration();
  Seconds previous = 0.0;
  for (std::size_t i = 0; i < track.phonemes.size(); ++i) {
    auto& p = track.phonemes[i];
    p.start = previous;
    Seconds end = i + 1 == track.phonemes.size()
                      ? duration
                      : std::clamp(time_through(warp.path, p.end), previous, duration);
    p.end = end;
    previous = end;
  }
  // Drop phonemes the warp squeezed to nothing (SIL mostly), keeping the cover contiguous.
  Timeline<Phoneme> kept;
  for (auto& p : track.phonemes) {
    if (p.end - p.start < 1e-6) {
      if (!kept.empty()) kept.back().end = p.end;
      continue;
    }
    kept.push_back(std::move(p));
  }
  if (!kept.empty()) kept.front().start = 0.0;
  track.phonemes = std::move(kept);
  for (std::size_t w = 0; w < track.words.size(); ++w) {
    Seconds start = duration, end = 0.0;
    for (const auto& p : track.phonemes) {
      if (p.value.word == static_cast<int>(w)) start = std::min(start, p.start), end = p.end;
    }
    if (end < start) start = end = time_through(warp.path, track.words[w].start);
    track.words[w].start = start;
    track.words[w].end = end;
  }
  return track;
}

// Phones for pocketsphinx: the CMU dictionary's first pronunciation, else the synthetic
// rendering's phonemes for the word (espeak's letter-to-sound rules, numbers expanded).
std::vector<detail::WordToAlign> pronunciations(const SpeechTrack& synthetic) {
  std::vector<detail::WordToAlign> words(synthetic.words.size());
  std::vector<bool> in_dictionary(synthetic.words.size(), false);
  for (std::size_t w = 0; w < synthetic.words.size(); ++w) {
    auto entries = detail::CmuDictionary::instance().lookup(synthetic.words[w].value.text);
    if (entries.empty()) continue;
    in_dictionary[w] = true;
    for (const auto& phone : entries.front())
      words[w].phones.push_back(parse_arpabet(phone).symbol);
  }
  for (const auto& p : synthetic.phonemes) {
    if (p.value.word >= 0 && !in_dictionary[p.value.word])
      words[p.value.word].phones.push_back(p.value.symbol);
  }
  return words;
}

// English extensions of the inventory map onto the nearest sound the acoustic model knows.
std::string acoustic_symbol(const std::string& symbol) {
  if (symbol == "TS") return "S";
  if (symbol == "DZ") return "Z";
  if (symbol == "KH") return "HH";
  if (symbol == "UE") return "UW";
  if (symbol == "OE") return "ER";
  return symbol;
}

SpeechTrack acoustic_track(const detail::AcousticAlignment& aligned, const SpeechTrack& synthetic,
                           const audio::AudioBuffer& audio) {
  SpeechTrack track;
  track.language = synthetic.language;
  track.audio = audio;
  std::vector<int> word_index(synthetic.words.size(), -1);
  for (const auto& phone : aligned.phones) {
    Phoneme p{phone.symbol, -1, -1};
    if (phone.word >= 0 && phone.word < static_cast<int>(synthetic.words.size())) {
      if (word_index[phone.word] < 0) {
        word_index[phone.word] = static_cast<int>(track.words.size());
        track.words.push_back({synthetic.words[phone.word].value, phone.start, phone.end});
      }
      p.word = word_index[phone.word];
      track.words.back().end = phone.end;
    }
    track.phonemes.push_back({std::move(p), phone.start, phone.end});
  }
  // Stress from the synthetic rendering where the word's vowels line up.
  for (std::size_t w = 0; w < synthetic.words.size(); ++w) {
    if (word_index[w] < 0) continue;
    std::vector<int> stresses;
    for (const auto& p : synthetic.phonemes) {
      if (p.value.word == static_cast<int>(w) &&
          find_phoneme(p.value.symbol)->phoneme_class == PhonemeClass::vowel)
        stresses.push_back(p.value.stress);
    }
    std::size_t k = 0;
    for (auto& p : track.phonemes) {
      if (p.value.word == word_index[w] &&
          find_phoneme(p.value.symbol)->phoneme_class == PhonemeClass::vowel && k < stresses.size())
        p.value.stress = stresses[k++];
    }
  }
  return track;
}

void check_audio(const audio::AudioBuffer& audio) {
  if (audio.samples.empty()) fail("audio is empty: nothing to align");
  float peak = 0.0f;
  for (float s : audio.samples) peak = std::max(peak, std::abs(s));
  if (peak < 1e-4f) fail("audio is silent: nothing to align");
  if (audio.duration() > kMaxAlignSeconds)
    fail("audio is {:.0f} s long, more than the {:.0f} s one alignment takes; align it in parts",
         audio.duration(), kMaxAlignSeconds);
}

}  // namespace

std::string_view to_string(AlignMethod method) {
  switch (method) {
    case AlignMethod::automatic:
      return "automatic";
    case AlignMethod::acoustic:
      return "acoustic";
    case AlignMethod::dtw:
      return "dtw";
  }
  return "automatic";
}

Alignment align(const audio::AudioBuffer& input, std::string_view transcript,
                const AlignOptions& options) {
  text::check_text(transcript, "transcript", kMaxTextBytes);
  auto audio = audio::resample(input, audio::kInternalSampleRate);
  check_audio(audio);
  const bool english = options.language.starts_with("en");
  AlignMethod method = options.method;
  if (method == AlignMethod::automatic) method = english ? AlignMethod::acoustic : AlignMethod::dtw;
  if (method == AlignMethod::acoustic && !english)
    fail("acoustic alignment is for English only, not '{}'; use the dtw method", options.language);

  auto warp = warp_to(audio, transcript, options.language);
  Alignment result;
  result.method = method;
  result.confidence = warp.confidence;
  if (result.confidence < options.min_confidence) {
    auto message = fmt::format(
        "the transcript does not seem to match the audio (confidence {:.2f}, below {:.2f})",
        result.confidence, options.min_confidence);
    if (options.strict) throw Error(message);
    log::warn("{}; timings may be wrong", message);
  }
  if (method == AlignMethod::acoustic) {
    auto words = pronunciations(warp.synthetic);
    for (auto& word : words) {
      for (auto& phone : word.phones) phone = acoustic_symbol(phone);
    }
    if (auto aligned = detail::align_phones(audio, words)) {
      result.track = acoustic_track(*aligned, warp.synthetic, audio);
    } else {
      log::warn("acoustic alignment found no path; falling back to time warping");
      result.method = AlignMethod::dtw;
      result.track = carry_through(warp, audio);
    }
  } else {
    result.track = carry_through(warp, audio);
  }
  check_track(result.track);
  return result;
}

Recognition recognize(const audio::AudioBuffer& input, const RecognizeOptions& options) {
  Recognition result;
  if (!options.language.starts_with("en")) return result;
  auto audio = audio::resample(input, audio::kInternalSampleRate);
  check_audio(audio);
  auto words = detail::recognize_words(audio);
  for (const auto& word : words) result.text += (result.text.empty() ? "" : " ") + word;
  if (result.text.empty()) {
    result.alignment.track.language = options.language;
    result.alignment.track.audio = audio;
    return result;
  }
  AlignOptions align_options;
  align_options.language = options.language;
  align_options.strict = false;
  align_options.min_confidence = 0.0;
  result.alignment = align(audio, result.text, align_options);
  return result;
}

}  // namespace orate::speech
