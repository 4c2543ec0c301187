// Lip sync without a learned model, for docs/benchmarks.md:
//   - bilabial closure on /p b m/ in synthetic speech with known timings (espeak-ng voices and
//     rates, flite), for the coarticulation model alone and after articulation correction; the
//     closure criteria are face::ClosureCriteria's defaults (docs/face.md);
//   - how far the other rules hold: lower lip at the teeth on /f v/, rounding on /w uw ow/;
//   - speed: coarticulation + correction, and the audio-only model, for 60 s of speech.
//
//   eval_face [--fps N] [--misses] [--model FILE]
//     N: animation frame rate, default 30; --misses lists the bilabials the model alone leaves
//     open; --model adds the learned lip model (face/lip_model.hpp) with these weights: closure on
//     the same speech (phonemes and audio, and audio only) and its speed.
#include <algorithm>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <string>
#include <vector>

#include "bilabial_sentences.hpp"
#include "orate/audio/features.hpp"
#include "orate/core/log.hpp"
#include "orate/face/articulation.hpp"
#include "orate/face/coarticulation.hpp"
#include "orate/face/lip_metrics.hpp"
#include "orate/face/lip_model.hpp"
#include "orate/speech/phonemes.hpp"
#include "orate/speech/tts.hpp"

using namespace orate;

namespace {


// A few sentences with f, v, rounded and open vowels for the other rules.
const char* kOtherRules[] = {
    "Five very vivid fever dreams of food would move you.",
    "We were wondering who would want to go over to the zoo.",
    "Father's cat sat on a hot car, and the cow had a nap.",
};

struct Condition {
  std::string name;
  speech::TtsOptions tts;
};

std::vector<Condition> conditions() {
  std::vector<Condition> out;
  auto espeak = [&](std::string name, std::string voice, int rate) {
    Condition c{std::move(name), {}};
    c.tts.voice = std::move(voice);
    c.tts.rate_wpm = rate;
    out.push_back(std::move(c));
  };
  espeak("espeak en-us, 175 wpm", "", 175);
  espeak("espeak en-us, 130 wpm", "", 130);
  espeak("espeak en-us, 260 wpm", "", 260);
  espeak("espeak en-us f3, 175 wpm", "f3", 175);
  espeak("espeak en-us m3, 220 wpm", "m3", 220);
  Condition flite{"flite slt", {}};
  flite.tts.engine = speech::TtsEngine::flite;
  out.push_back(flite);
  return out;
}

double seconds_since(std::chrono::steady_clock::time_point start) {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
}

double median(std::vector<double> values) {
  std::sort(values.begin(), values.end());
  return values[values.size() / 2];
}

}  // namespace

int main(int argc, char** argv) {
  double fps = 30.0;
  bool list_misses = false;
  std::string model_file;
  for (int i = 1; i < argc; ++i) {
    std::string arg = argv[i];
    if (arg == "--fps" && i + 1 < argc) fps = std::atof(argv[++i]);
    else if (arg == "--misses") list_misses = true;
    else if (arg == "--model" && i + 1 < argc) model_file = argv[++i];
  }
  log::set_level(log::Level::error);

  audio::FeatureOptions feature_options;
  feature_options.fps = fps;
  face::CoarticulationOptions model_options;
  face::CorrectionOptions correction_options;
  face::ClosureCriteria criteria;

  std::printf("## Bilabial closure (%.0f fps)\n\n", fps);
  std::printf("Closed: at the phoneme's midpoint mouthClose >= %.2f, jawOpen - mouthClose <= %.2f, "
              "mouthLowerDown/UpperUp <= %.2f, mouthFunnel <= %.2f.\n\n",
              criteria.min_mouth_close, criteria.max_lip_gap, criteria.max_lip_part,
              criteria.max_funnel);
  std::printf("| speech | /p b m/ | model alone | after correction |\n|---|---|---|---|\n");
  int all_total = 0, all_raw = 0, all_fixed = 0;
  // The price of closing: how open the vowels next to a bilabial stay (model alone).
  double vowel_gap = 0.0, vowel_jaw = 0.0;
  int vowels_by_bilabials = 0;
  const auto all_conditions = conditions();
  for (const auto& condition : all_conditions) {
    int total = 0, raw_closed = 0, fixed_closed = 0;
    for (const char* sentence : bench::kBilabialSentences) {
      auto speech = speech::synthesize(sentence, condition.tts);
      auto features = audio::extract_features(speech.audio, feature_options);
      auto raw = face::coarticulate(speech, features, model_options);
      auto fixed = face::correct_articulation(raw, speech, correction_options);
      auto before = face::bilabial_closure(raw, speech, criteria);
      auto after = face::bilabial_closure(fixed, speech, criteria);
      if (&condition == &all_conditions.front()) {
        for (std::size_t i = 0; i < speech.phonemes.size(); ++i) {
          const auto& p = speech.phonemes[i];
          if (speech::viseme_of(p.value.symbol) != speech::Viseme::open_vowel) continue;
          auto bilabial = [&](std::size_t j) {
            return j < speech.phonemes.size() &&
                   speech::viseme_of(speech.phonemes[j].value.symbol) == speech::Viseme::bilabial;
          };
          if (!bilabial(i - 1) && !bilabial(i + 1)) continue;
          double mid = 0.5 * (p.start + p.end);
          vowel_gap += raw.sample(face::BlendShape::jawOpen, mid) -
                       raw.sample(face::BlendShape::mouthClose, mid);
          vowel_jaw += raw.sample(face::BlendShape::jawOpen, mid);
          ++vowels_by_bilabials;
        }
      }
      if (list_misses)
        for (const auto& miss : before.misses)
          std::printf("  miss: %s | %s at %.3f s: jawOpen %.3f, mouthClose %.3f\n",
                      condition.name.c_str(), miss.symbol.c_str(), miss.time, miss.jaw_open,
                      miss.mouth_close);
      total += before.total;
      raw_closed += before.closed;
      fixed_closed += after.closed;
    }
    std::printf("| %s | %d | %.1f%% | %.1f%% |\n", condition.name.c_str(), total,
                100.0 * raw_closed / std::max(total, 1), 100.0 * fixed_closed / std::max(total, 1));
    all_total += total;
    all_raw += raw_closed;
    all_fixed += fixed_closed;
  }
  std::printf("| **all** | %d | %.1f%% | %.1f%% |\n\n", all_total,
              100.0 * all_raw / std::max(all_total, 1), 100.0 * all_fixed / std::max(all_total, 1));
  std::printf("Open vowels next to /p b m/ (%s, model alone): %d, mean jawOpen %.2f and "
              "lip gap (jawOpen - mouthClose) %.2f at their midpoints.\n\n",
              all_conditions.front().name.c_str(), vowels_by_bilabials,
              vowel_jaw / std::max(vowels_by_bilabials, 1),
              vowel_gap / std::max(vowels_by_bilabials, 1));

  // The other rules, at the phoneme midpoints, espeak default voice.
  std::printf("## Labiodentals and rounding (espeak en-us, 175 wpm)\n\n");
  std::printf("| rule | phonemes | mean before | mean after |\n|---|---|---|---|\n");
  double roll_raw = 0, roll_fixed = 0, pucker_raw = 0, pucker_fixed = 0, jaw_raw = 0, jaw_fixed = 0;
  int labiodentals = 0, rounded = 0, open_vowels = 0;
  for (const char* sentence : kOtherRules) {
    auto speech = speech::synthesize(sentence, {});
    auto features = audio::extract_features(speech.audio, feature_options);
    auto raw = face::coarticulate(speech, features, model_options);
    auto fixed = face::correct_articulation(raw, speech, correction_options);
    for (const auto& p : speech.phonemes) {
      double mid = 0.5 * (p.start + p.end);
      auto viseme = speech::viseme_of(p.value.symbol);
      if (viseme == speech::Viseme::labiodental) {
        ++labiodentals;
        roll_raw += raw.sample(face::BlendShape::mouthRollLower, mid);
        roll_fixed += fixed.sample(face::BlendShape::mouthRollLower, mid);
      } else if (viseme == speech::Viseme::open_vowel) {
        ++open_vowels;
        auto gap = [&](const face::FaceTrack& f) {
          return f.sample(face::BlendShape::jawOpen, mid) - f.sample(face::BlendShape::mouthClose, mid);
        };
        jaw_raw += gap(raw);
        jaw_fixed += gap(fixed);
      } else if (p.value.symbol == "W" || p.value.symbol == "UW" || p.value.symbol == "OW") {
        ++rounded;
        pucker_raw += raw.sample(face::BlendShape::mouthPucker, mid);
        pucker_fixed += fixed.sample(face::BlendShape::mouthPucker, mid);
      }
    }
  }
  std::printf("| mouthRollLower on /f v/ | %d | %.2f | %.2f |\n", labiodentals,
              roll_raw / std::max(labiodentals, 1), roll_fixed / std::max(labiodentals, 1));
  std::printf("| mouthPucker on /w uw ow/ | %d | %.2f | %.2f |\n", rounded,
              pucker_raw / std::max(rounded, 1), pucker_fixed / std::max(rounded, 1));
  std::printf("| lip gap (jawOpen - mouthClose) on open vowels | %d | %.2f | %.2f |\n\n", open_vowels,
              jaw_raw / std::max(open_vowels, 1), jaw_fixed / std::max(open_vowels, 1));

  // Speed: one long utterance of at least 60 s, timed per 60 s of speech.
  std::string text;
  speech::SpeechTrack long_speech;
  while (long_speech.audio.duration() < 60.0) {
    for (const char* sentence : bench::kBilabialSentences) (text += sentence) += " ";
    long_speech = speech::synthesize(text, {});
  }
  double duration = long_speech.audio.duration();
  auto start = std::chrono::steady_clock::now();
  auto features = audio::extract_features(long_speech.audio, feature_options);
  double feature_seconds = seconds_since(start);
  constexpr int kRuns = 15;
  std::vector<double> model, correction, audio_only;
  for (int run = 0; run < kRuns; ++run) {
    start = std::chrono::steady_clock::now();
    auto raw = face::coarticulate(long_speech, features, model_options);
    model.push_back(seconds_since(start));
    start = std::chrono::steady_clock::now();
    auto fixed = face::correct_articulation(raw, long_speech, correction_options);
    correction.push_back(seconds_since(start));
    start = std::chrono::steady_clock::now();
    auto heard = face::coarticulate_audio(features, {});
    audio_only.push_back(seconds_since(start));
  }
  double per_minute = 60.0 / duration;
  std::printf("## Speed (%.1f s of speech, %zu phonemes, median of %d runs, scaled to 60 s)\n\n",
              duration, long_speech.phonemes.size(), kRuns);
  std::printf("| step | ms per 60 s of speech |\n|---|---|\n");
  std::printf("| coarticulation model | %.2f |\n", 1000.0 * median(model) * per_minute);
  std::printf("| articulation correction | %.2f |\n", 1000.0 * median(correction) * per_minute);
  std::printf("| model + correction | %.2f |\n",
              1000.0 * (median(model) + median(correction)) * per_minute);
  std::printf("| audio-only model | %.2f |\n", 1000.0 * median(audio_only) * per_minute);
  std::printf("| (audio features, for reference) | %.2f |\n", 1000.0 * feature_seconds * per_minute);
  if (model_file.empty()) return 0;

  // The learned model on the same speech: with phonemes and audio, and from the audio alone.
  const auto learned_model = face::LipModel::load(model_file);
  face::LipModelOptions with_phonemes, audio_alone;
  with_phonemes.fps = audio_alone.fps = fps;
  audio_alone.use_phonemes = false;
  std::printf("\n## Learned lip model (%s)\n\n%s\n\n", model_file.c_str(),
              learned_model.config().description.c_str());
  std::printf("| speech | /p b m/ | phonemes + audio | after correction | audio only | after "
              "correction |\n|---|---|---|---|---|---|\n");
  int totals[5] = {0, 0, 0, 0, 0};
  for (const auto& condition : all_conditions) {
    int total = 0, closed[4] = {0, 0, 0, 0};
    for (const char* sentence : bench::kBilabialSentences) {
      auto speech = speech::synthesize(sentence, condition.tts);
      int k = 0;
      for (const auto* o : {&with_phonemes, &audio_alone}) {
        auto raw = learned_model.animate(speech, *o);
        auto before = face::bilabial_closure(raw, speech, criteria);
        auto after = face::bilabial_closure(face::correct_articulation(raw, speech, correction_options),
                                            speech, criteria);
        if (k == 0) total += before.total;
        closed[k++] += before.closed;
        closed[k++] += after.closed;
      }
    }
    std::printf("| %s | %d | %.1f%% | %.1f%% | %.1f%% | %.1f%% |\n", condition.name.c_str(), total,
                100.0 * closed[0] / std::max(total, 1), 100.0 * closed[1] / std::max(total, 1),
                100.0 * closed[2] / std::max(total, 1), 100.0 * closed[3] / std::max(total, 1));
    totals[0] += total;
    for (int k = 0; k < 4; ++k) totals[k + 1] += closed[k];
  }
  std::printf("| **all** | %d | %.1f%% | %.1f%% | %.1f%% | %.1f%% |\n\n", totals[0],
              100.0 * totals[1] / std::max(totals[0], 1), 100.0 * totals[2] / std::max(totals[0], 1),
              100.0 * totals[3] / std::max(totals[0], 1), 100.0 * totals[4] / std::max(totals[0], 1));

  std::vector<double> learned, learned_run;
  auto inputs = face::make_lip_inputs(
      audio::extract_features(long_speech.audio, face::lip_feature_options(learned_model.config())), &long_speech);
  for (int run = 0; run < kRuns; ++run) {
    start = std::chrono::steady_clock::now();
    auto lips = learned_model.animate(long_speech, with_phonemes);
    learned.push_back(seconds_since(start));
    start = std::chrono::steady_clock::now();
    auto out = learned_model.run(inputs);
    learned_run.push_back(seconds_since(start));
  }
  std::printf("| step | ms per 60 s of speech |\n|---|---|\n");
  std::printf("| learned model, network only | %.2f |\n", 1000.0 * median(learned_run) * per_minute);
  std::printf("| learned model with its features and resampling (LipModel::animate) | %.2f |\n",
              1000.0 * median(learned) * per_minute);
  std::printf("\nStreaming lookahead: %d frames = %.3f s.\n", learned_model.config().lookahead_frames(),
              learned_model.config().lookahead_seconds());
  return 0;
}
