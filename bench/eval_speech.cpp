// Accuracy of the speech front end, for docs/benchmarks.md:
//   - alignment boundary errors against known timings: speech synthesised by espeak-ng (other
//     voices, rates and pitches than the aligner's own rendering) and by flite, aligned back from
//     the audio and the text alone, per method;
//   - against the Gentle alignment of the shared TTS sample;
//   - Mandarin (espeak cmn) by the DTW path;
//   - matched vs mismatched transcript confidence;
//   - recognition word error rate.
//
//   eval_speech [--data DIR]      (DIR: the shared data folder; default ../shared/data)
#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <map>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "orate/audio/audio.hpp"
#include "orate/core/log.hpp"
#include "orate/speech/align.hpp"
#include "orate/speech/tts.hpp"

using namespace orate;
using namespace orate::speech;

namespace {

const char* kEnglish[] = {
    "The quick brown fox jumps over the lazy dog near the river bank.",
    "Please call Stella and ask her to bring these things with her from the store.",
    "Six spoons of fresh snow peas, five thick slabs of blue cheese, and maybe a snack.",
    "We also need a small plastic snake and a big toy frog for the kids.",
    "She can scoop these things into three red bags, and we will go meet her on Wednesday.",
    "When the sunlight strikes raindrops in the air, they act as a prism and form a rainbow.",
    "I have three ideas about how we could improve the onboarding process next quarter.",
    "Turn left at the second traffic light, then walk straight ahead for about two hundred meters.",
    "Thank you all for coming today; I am really happy to see so many familiar faces.",
    "Why would anyone want to build a robot that only speaks in questions?",
    "My favourite number is seven, but my brother prefers forty two for obvious reasons.",
    "Before the meeting starts, let us review the budget and the schedule once more.",
};

const char* kMandarin[] = {
    "今天天气很好，我们一起去公园散步吧。", "你好，我有三个想法，想和大家分享一下。",
    "请向左转，然后一直往前走大约两百米。", "谢谢你们今天来参加我们的会议。",
    "为什么这个问题这么难回答呢？",         "我最喜欢的数字是七，我哥哥喜欢四十二。",
};

struct Stats {
  std::vector<double> errors;
  void add(double e) { errors.push_back(std::abs(e)); }
  double mean() const {
    double s = 0;
    for (double e : errors) s += e;
    return errors.empty() ? NAN : s / static_cast<double>(errors.size());
  }
  double percentile(double p) const {
    if (errors.empty()) return NAN;
    auto sorted = errors;
    std::sort(sorted.begin(), sorted.end());
    auto last = static_cast<double>(sorted.size() - 1);
    auto index = static_cast<std::size_t>(std::min(last, p * static_cast<double>(sorted.size())));
    return sorted[index];
  }
  void print(const std::string& name) const {
    std::printf("| %-44s | %6zu | %7.1f | %7.1f | %7.1f |\n", name.c_str(), errors.size(),
                mean() * 1000, percentile(0.5) * 1000, percentile(0.95) * 1000);
  }
};

// Phoneme boundaries (each phoneme's start and end inside words) of the words whose phoneme
// counts agree; word boundaries of every word. Returns the fraction of words compared.
double compare(const SpeechTrack& reference, const SpeechTrack& aligned, Stats& phonemes,
               Stats& words) {
  std::size_t n = std::min(reference.words.size(), aligned.words.size());
  int compared = 0;
  for (std::size_t w = 0; w < n; ++w) {
    words.add(reference.words[w].start - aligned.words[w].start);
    words.add(reference.words[w].end - aligned.words[w].end);
    std::vector<const Timed<Phoneme>*> a, b;
    for (const auto& p : reference.phonemes)
      if (p.value.word == static_cast<int>(w)) a.push_back(&p);
    for (const auto& p : aligned.phonemes)
      if (p.value.word == static_cast<int>(w)) b.push_back(&p);
    if (a.size() != b.size() || a.empty()) continue;
    ++compared;
    for (std::size_t k = 0; k < a.size(); ++k) {
      phonemes.add(a[k]->start - b[k]->start);
      if (k + 1 == a.size()) phonemes.add(a[k]->end - b[k]->end);
    }
  }
  return n ? static_cast<double>(compared) / static_cast<double>(n) : 0.0;
}

struct Voice {
  std::string name;
  TtsOptions options;
};

std::vector<Voice> english_voices() {
  std::vector<Voice> voices;
  auto espeak = [&](std::string variant, int rate, int pitch) {
    TtsOptions o;
    o.voice = variant;
    o.rate_wpm = rate;
    o.pitch = pitch;
    voices.push_back({"espeak " + variant + " " + std::to_string(rate) + " wpm", o});
  };
  espeak("f3", 150, 70);
  espeak("m3", 210, 40);
  espeak("klatt", 170, 50);
  for (std::string voice : {"slt", "kal"}) {
    TtsOptions o;
    o.engine = TtsEngine::flite;
    o.voice = voice;
    voices.push_back({"flite " + voice, o});
  }
  return voices;
}

std::vector<std::string> split_words(const std::string& text) {
  std::vector<std::string> out;
  std::string current;
  for (char c : text) {
    if (std::isalnum(static_cast<unsigned char>(c)) || c == '\'') {
      current += static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
    } else if (!current.empty()) {
      out.push_back(current);
      current.clear();
    }
  }
  if (!current.empty()) out.push_back(current);
  return out;
}

// Word error rate: edit distance over words / reference length.
double word_errors(const std::string& reference, const std::string& hypothesis, int& length) {
  auto r = split_words(reference), h = split_words(hypothesis);
  std::vector<std::vector<int>> d(r.size() + 1, std::vector<int>(h.size() + 1));
  for (std::size_t i = 0; i <= r.size(); ++i) d[i][0] = static_cast<int>(i);
  for (std::size_t j = 0; j <= h.size(); ++j) d[0][j] = static_cast<int>(j);
  for (std::size_t i = 1; i <= r.size(); ++i)
    for (std::size_t j = 1; j <= h.size(); ++j)
      d[i][j] =
          std::min({d[i - 1][j] + 1, d[i][j - 1] + 1, d[i - 1][j - 1] + (r[i - 1] != h[j - 1])});
  length = static_cast<int>(r.size());
  return d[r.size()][h.size()];
}

std::string read_all(const std::string& path) {
  std::ifstream in(path);
  return {std::istreambuf_iterator<char>(in), {}};
}

}  // namespace

int main(int argc, char** argv) {
  log::set_level(log::Level::error);
  std::string data = "../shared/data";
  for (int i = 1; i + 1 < argc; ++i)
    if (std::string(argv[i]) == "--data") data = argv[i + 1];

  using clock = std::chrono::steady_clock;
  double align_seconds = 0.0, audio_seconds = 0.0;

  std::printf("## Alignment boundary error against known timings (ms)\n\n");
  std::printf("| %-44s | %6s | %7s | %7s | %7s |\n", "speech, method, boundaries", "n", "mean",
              "median", "p95");
  std::printf("|%s|%s|%s|%s|%s|\n", std::string(46, '-').c_str(), "--------", "---------",
              "---------", "---------");
  std::map<std::string, double> coverage;
  Stats matched_confidence, mismatched_confidence;
  for (const auto& voice : english_voices()) {
    for (auto method : {AlignMethod::acoustic, AlignMethod::dtw}) {
      Stats phonemes, words;
      double covered = 0.0;
      for (std::size_t s = 0; s < std::size(kEnglish); ++s) {
        auto speech = synthesize(kEnglish[s], voice.options);
        AlignOptions options;
        options.method = method;
        options.strict = false;
        auto start = clock::now();
        auto result = align(speech.audio, kEnglish[s], options);
        align_seconds += std::chrono::duration<double>(clock::now() - start).count();
        audio_seconds += speech.audio.duration();
        covered += compare(speech, result.track, phonemes, words);
        if (method == AlignMethod::acoustic) {
          matched_confidence.add(result.confidence);
          const char* other = kEnglish[(s + 5) % std::size(kEnglish)];
          auto wrong = align(speech.audio, other, options);
          mismatched_confidence.add(wrong.confidence);
          if (wrong.confidence >= options.min_confidence)
            std::fprintf(stderr, "false accept (%.2f): %s | audio: %s | text: %s\n",
                         wrong.confidence, voice.name.c_str(), kEnglish[s], other);
          if (result.confidence < options.min_confidence)
            std::fprintf(stderr, "false reject (%.2f): %s | %s\n", result.confidence,
                         voice.name.c_str(), kEnglish[s]);
        }
      }
      std::string name = voice.name + ", " + std::string(to_string(method));
      phonemes.print(name + ", phonemes");
      words.print(name + ", words");
      coverage[name] = covered / static_cast<double>(std::size(kEnglish));
    }
  }
  {
    Stats phonemes, words;
    double covered = 0.0;
    for (std::size_t s = 0; s < std::size(kMandarin); ++s) {
      const char* sentence = kMandarin[s];
      TtsOptions o;
      o.language = "cmn";
      o.voice = "f3";
      o.rate_wpm = 150;
      o.pitch = 65;
      auto speech = synthesize(sentence, o);
      AlignOptions options;
      options.language = "cmn";
      options.strict = false;
      auto result = align(speech.audio, sentence, options);
      covered += compare(speech, result.track, phonemes, words);
      matched_confidence.add(result.confidence);
      auto wrong = align(speech.audio, kMandarin[(s + 3) % std::size(kMandarin)], options);
      mismatched_confidence.add(wrong.confidence);
    }
    phonemes.print("espeak cmn f3 150 wpm, dtw, phonemes");
    words.print("espeak cmn f3 150 wpm, dtw, words");
    coverage["espeak cmn f3 150 wpm, dtw"] = covered / static_cast<double>(std::size(kMandarin));
  }
  std::printf(
      "\nPhoneme boundaries are compared in words whose phoneme counts agree; share of "
      "words compared:\n\n");
  for (const auto& [name, share] : coverage)
    std::printf("- %s: %.0f%%\n", name.c_str(), share * 100);
  std::printf("\nAlignment speed (English, both methods): %.3f s of compute per s of audio\n",
              align_seconds / audio_seconds);

  std::printf("\n## Confidence, right vs wrong transcript\n\n");
  auto count_at_least = [](const Stats& stats, double threshold) {
    return std::count_if(stats.errors.begin(), stats.errors.end(),
                         [&](double c) { return c >= threshold; });
  };
  std::printf(
      "- at the default threshold 0.5: %td of %zu right transcripts refused, %td of %zu "
      "wrong ones accepted\n",
      static_cast<std::ptrdiff_t>(matched_confidence.errors.size()) -
          count_at_least(matched_confidence, 0.5),
      matched_confidence.errors.size(), count_at_least(mismatched_confidence, 0.5),
      mismatched_confidence.errors.size());
  std::printf("- right: mean %.2f, min %.2f (n=%zu)\n", matched_confidence.mean(),
              *std::min_element(matched_confidence.errors.begin(), matched_confidence.errors.end()),
              matched_confidence.errors.size());
  std::printf(
      "- wrong: mean %.2f, max %.2f (n=%zu)\n", mismatched_confidence.mean(),
      *std::max_element(mismatched_confidence.errors.begin(), mismatched_confidence.errors.end()),
      mismatched_confidence.errors.size());

  std::printf("\n## Gentle alignment of the shared TTS sample (ms)\n\n");
  std::string sample = data + "/speech/tts-alignment-sample/";
  std::string transcript = read_all(sample + "tts.txt");
  if (transcript.empty()) {
    std::printf("(shared data not found at %s)\n", data.c_str());
  } else {
    auto gentle = nlohmann::json::parse(read_all(sample + "tts_align.txt"));
    auto audio = audio::load_audio(sample + "tts.wav");
    for (auto method : {AlignMethod::acoustic, AlignMethod::dtw}) {
      AlignOptions options;
      options.method = method;
      options.strict = false;
      auto result = align(audio, transcript, options);
      Stats words, phones;
      const auto& g = gentle["words"];
      for (std::size_t w = 0; w < std::min(g.size(), result.track.words.size()); ++w) {
        if (g[w]["case"] != "success") continue;
        const auto& mine = result.track.words[w];
        words.add(g[w]["start"].get<double>() - mine.start);
        words.add(g[w]["end"].get<double>() - mine.end);
        std::vector<const Timed<Phoneme>*> ours;
        for (const auto& p : result.track.phonemes)
          if (p.value.word == static_cast<int>(w)) ours.push_back(&p);
        if (ours.size() != g[w]["phones"].size()) continue;
        double t = g[w]["start"].get<double>();
        for (std::size_t k = 0; k < ours.size(); ++k) {
          phones.add(t - ours[k]->start);
          t += g[w]["phones"][k]["duration"].get<double>();
        }
      }
      std::string name = std::string("tts.wav vs Gentle, ") + std::string(to_string(method));
      phones.print(name + ", phonemes");
      words.print(name + ", words");
      std::printf("  (confidence %.2f)\n", result.confidence);
    }
  }

  std::printf("\n## Recognition word error rate (audio only, English)\n\n");
  int errors = 0, length = 0;
  for (const auto& voice : english_voices()) {
    int voice_errors = 0, voice_length = 0;
    for (const char* sentence : kEnglish) {
      auto speech = synthesize(sentence, voice.options);
      auto recognized = recognize(speech.audio);
      int n = 0;
      voice_errors += static_cast<int>(word_errors(sentence, recognized.text, n));
      voice_length += n;
    }
    std::printf("- %s: WER %.1f%% (%d words)\n", voice.name.c_str(),
                100.0 * voice_errors / voice_length, voice_length);
    errors += voice_errors;
    length += voice_length;
  }
  std::printf("- all synthetic: WER %.1f%% (%d words)\n", 100.0 * errors / length, length);
  if (!transcript.empty()) {
    auto recognized = recognize(audio::load_audio(sample + "tts.wav"));
    int n = 0;
    double e = word_errors(transcript, recognized.text, n);
    std::printf("- shared TTS sample, against tts.txt as written: WER %.1f%% (%d words)\n",
                100.0 * e / n, n);
    // The words as spoken: a recogniser writes "TTS" as "t t s" and 2023 as words.
    const char* spoken =
        "nice to meet you all this is a t t s synthesized audio for the diffuse style gesture "
        "plus entry to the genea challenge twenty twenty three demo video";
    e = word_errors(spoken, recognized.text, n);
    std::printf("- shared TTS sample, against its spoken form: WER %.1f%% (%d words): \"%s\"\n",
                100.0 * e / n, n, recognized.text.c_str());
  }
  return 0;
}
