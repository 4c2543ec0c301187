// The pocketsphinx aligner and recogniser on real data: the shared 9.3 s TTS sample
// (speech/tts-alignment-sample: tts.wav, tts.txt, and a Gentle alignment in tts_align.txt).
#include <gtest/gtest.h>

#include <algorithm>
#include <cctype>
#include <cmath>
#include <cstdlib>
#include <fstream>
#include <nlohmann/json.hpp>
#include <optional>
#include <string>
#include <thread>
#include <vector>

#include "orate/audio/audio.hpp"
#include "orate/core/error.hpp"
#include "pocketsphinx.hpp"
#include "test_data.hpp"

namespace orate::speech::detail {
namespace {

// Mean word-boundary error allowed against Gentle's word times (measured: about 17 ms).
constexpr Seconds kGentleWordBoundaryTolerance = 0.040;
// A transcript of other words must score at least this much worse per frame (measured: right
// transcript -5.7, transcripts of other sentences -11.0 to -12.6 nats/frame).
constexpr double kMismatchScoreMargin = 3.0;
// Share of the sample's dictionary words the recogniser must find, in order (measured: 16/18).
constexpr double kMinRecognisedShare = 0.7;
constexpr Seconds kTimeEpsilon = 1e-9;

// The sample's transcript as spoken. Words missing from the dictionary (TTS,
// DiffuseStyleGesture+, GENEA, 2023) are spelled with dictionary words that sound alike.
struct SpokenWord {
  std::string text;
  std::vector<std::string> sounds_like;  // empty: the word itself
};

const std::vector<SpokenWord>& sample_transcript() {
  static const std::vector<SpokenWord> words = {
      {"Nice", {}},
      {"to", {}},
      {"meet", {}},
      {"you", {}},
      {"all", {}},
      {"this", {}},
      {"is", {}},
      {"a", {}},
      {"TTS", {"tee", "tee", "s"}},
      {"synthesized", {}},
      {"audio", {}},
      {"for", {}},
      {"The", {}},
      {"DiffuseStyleGesture+", {"diffuse", "style", "gesture", "plus"}},
      {"entry", {}},
      {"to", {}},
      {"the", {}},
      {"GENEA", {"jenny", "a"}},
      {"Challenge", {}},
      {"2023", {"twenty", "twenty", "three"}},
      {"demo", {}},
      {"video", {}}};
  return words;
}

std::vector<std::string> first_pronunciation(const std::string& word) {
  auto pronunciations = CmuDictionary::instance().lookup(word);
  EXPECT_FALSE(pronunciations.empty()) << word;
  return pronunciations.empty() ? std::vector<std::string>{} : pronunciations.front();
}

std::vector<WordToAlign> to_align(const std::vector<SpokenWord>& words) {
  std::vector<WordToAlign> result;
  for (const auto& word : words) {
    WordToAlign entry;
    auto parts = word.sounds_like.empty() ? std::vector<std::string>{word.text} : word.sounds_like;
    for (const auto& part : parts) {
      auto phones = first_pronunciation(part);
      entry.phones.insert(entry.phones.end(), phones.begin(), phones.end());
    }
    result.push_back(std::move(entry));
  }
  return result;
}

std::vector<WordToAlign> to_align(const std::vector<std::string>& words) {
  std::vector<SpokenWord> spoken;
  for (const auto& word : words) spoken.push_back({word, {}});
  return to_align(spoken);
}

struct GentleWord {
  std::size_t index;  // into sample_transcript()
  Seconds start;
  Seconds end;
};

// Gentle's words that it aligned as themselves (not <unk>, not missing).
std::vector<GentleWord> gentle_words(const std::filesystem::path& file) {
  std::ifstream in(file);
  auto json = nlohmann::json::parse(in);
  std::vector<GentleWord> words;
  const auto& list = json.at("words");
  for (std::size_t i = 0; i < list.size(); ++i) {
    const auto& word = list[i];
    if (word.value("case", "") != "success" || word.value("alignedWord", "") == "<unk>") continue;
    words.push_back({i, word.at("start").get<double>(), word.at("end").get<double>()});
  }
  return words;
}

class SharedSample : public ::testing::Test {
 protected:
  void SetUp() override {
    wav_ = test::data_file("speech/tts-alignment-sample/tts.wav");
    gentle_ = test::data_file("speech/tts-alignment-sample/tts_align.txt");
    if (wav_.empty() || gentle_.empty()) GTEST_SKIP() << "shared data not available";
    audio_ = audio::load_audio(wav_);
  }

  std::filesystem::path wav_;
  std::filesystem::path gentle_;
  audio::AudioBuffer audio_;
};

void expect_contiguous(const AcousticAlignment& alignment, Seconds duration, std::size_t words) {
  ASSERT_FALSE(alignment.phones.empty());
  EXPECT_NEAR(alignment.phones.front().start, 0.0, kTimeEpsilon);
  EXPECT_NEAR(alignment.phones.back().end, duration, kTimeEpsilon);
  int last_word = -1;
  for (std::size_t i = 0; i < alignment.phones.size(); ++i) {
    const auto& phone = alignment.phones[i];
    EXPECT_GE(phone.end, phone.start) << i;
    if (i > 0) {
      EXPECT_NEAR(alignment.phones[i - 1].end, phone.start, kTimeEpsilon) << i;
    }
    if (phone.symbol == "SIL") {
      EXPECT_EQ(phone.word, -1);
      continue;
    }
    EXPECT_GE(phone.word, last_word) << i;
    EXPECT_LT(phone.word, static_cast<int>(words)) << i;
    last_word = phone.word;
  }
}

TEST(CmuDictionary, LooksUpWordsCaseInsensitively) {
  const auto& dictionary = CmuDictionary::instance();
  EXPECT_GT(dictionary.size(), 100000u);
  auto hello = dictionary.lookup("hello");
  ASSERT_FALSE(hello.empty());
  EXPECT_EQ(hello.front(), (std::vector<std::string>{"HH", "AH", "L", "OW"}));
  EXPECT_EQ(dictionary.lookup("HeLLo"), hello);
  EXPECT_GE(dictionary.lookup("read").size(), 2u);  // "read" and "read(2)"
  EXPECT_TRUE(dictionary.lookup("qxzvbnmw").empty());
  EXPECT_TRUE(dictionary.lookup("").empty());
}

TEST(PocketsphinxModel, EnvironmentOverridesTheFolder) {
  const char* previous = std::getenv("ORATE_POCKETSPHINX_MODEL_DIR");
  const std::string saved = previous ? previous : "";
  const std::string found = pocketsphinx_model_dir();
  EXPECT_TRUE(std::filesystem::exists(std::filesystem::path(found) / "en-us" / "mdef"));
  ::setenv("ORATE_POCKETSPHINX_MODEL_DIR", "/nonexistent/orate-model", 1);
  EXPECT_THROW(pocketsphinx_model_dir(), Error);
  if (previous) {
    ::setenv("ORATE_POCKETSPHINX_MODEL_DIR", saved.c_str(), 1);
  } else {
    ::unsetenv("ORATE_POCKETSPHINX_MODEL_DIR");
  }
}

TEST(AlignPhones, RejectsInvalidInput) {
  audio::AudioBuffer wrong_rate;
  wrong_rate.sample_rate = 22050;
  wrong_rate.samples.assign(22050, 0.0f);
  EXPECT_THROW(align_phones(wrong_rate, to_align(std::vector<std::string>{"hello"})), Error);

  audio::AudioBuffer silence;
  silence.samples.assign(16000, 0.0f);
  EXPECT_THROW(align_phones(silence, {WordToAlign{{"HH", "XX"}}}), Error);

  EXPECT_FALSE(align_phones(audio::AudioBuffer{}, to_align(std::vector<std::string>{"hello"})));
}

TEST(AlignPhones, TooShortForTheTranscriptGivesNoPath) {
  audio::AudioBuffer blip;
  blip.samples.assign(1600, 0.0f);  // 0.1 s: fewer frames than the phones need
  EXPECT_FALSE(align_phones(blip, to_align(sample_transcript())));
}

TEST_F(SharedSample, AlignsCloseToGentle) {
  auto words = to_align(sample_transcript());
  words[0].phones = {"N", "AY1", "S"};  // stress digits are accepted and dropped
  auto alignment = align_phones(audio_, words);
  ASSERT_TRUE(alignment);
  expect_contiguous(*alignment, audio_.duration(), words.size());
  EXPECT_EQ(alignment->phones[1].symbol, "N");

  std::vector<Seconds> first_start(words.size(), -1.0);
  std::vector<Seconds> last_end(words.size(), -1.0);
  for (const auto& phone : alignment->phones) {
    if (phone.word < 0) continue;
    if (first_start[phone.word] < 0) first_start[phone.word] = phone.start;
    last_end[phone.word] = phone.end;
  }
  double total = 0.0;
  int count = 0;
  for (const auto& reference : gentle_words(gentle_)) {
    ASSERT_LT(reference.index, words.size());
    total += std::abs(first_start[reference.index] - reference.start);
    total += std::abs(last_end[reference.index] - reference.end);
    count += 2;
  }
  ASSERT_GT(count, 20);
  const double mean_error = total / count;
  RecordProperty("mean_word_boundary_error_ms", std::to_string(mean_error * 1000.0));
  RecordProperty("mean_frame_score", std::to_string(alignment->mean_frame_score));
  EXPECT_LT(mean_error, kGentleWordBoundaryTolerance);
  EXPECT_LT(alignment->mean_frame_score, 0.0);
}

TEST_F(SharedSample, WrongTranscriptScoresClearlyLower) {
  auto right = align_phones(audio_, to_align(sample_transcript()));
  ASSERT_TRUE(right);
  const std::vector<std::string> other = {"the",   "quick",     "brown", "fox", "jumps",
                                          "over",  "the",       "lazy",  "dog", "she",
                                          "sells", "seashells", "by",    "the", "seashore"};
  auto wrong = align_phones(audio_, to_align(other));
  if (wrong) {
    RecordProperty("right_score", std::to_string(right->mean_frame_score));
    RecordProperty("wrong_score", std::to_string(wrong->mean_frame_score));
    EXPECT_LT(wrong->mean_frame_score, right->mean_frame_score - kMismatchScoreMargin);
  }
  // Far too few words for the speech: silence cannot soak up the rest for free.
  auto one_word = align_phones(audio_, to_align(std::vector<std::string>{"hello"}));
  if (one_word) {
    EXPECT_LT(one_word->mean_frame_score, right->mean_frame_score - kMismatchScoreMargin);
  }
}

TEST_F(SharedSample, SameResultFromConcurrentCalls) {
  const auto words = to_align(sample_transcript());
  auto serial = align_phones(audio_, words);
  ASSERT_TRUE(serial);
  std::optional<AcousticAlignment> a;
  std::optional<AcousticAlignment> b;
  std::thread first([&] { a = align_phones(audio_, words); });
  std::thread second([&] { b = align_phones(audio_, words); });
  first.join();
  second.join();
  for (const auto* result : {&a, &b}) {
    ASSERT_TRUE(*result);
    ASSERT_EQ((*result)->phones.size(), serial->phones.size());
    EXPECT_DOUBLE_EQ((*result)->mean_frame_score, serial->mean_frame_score);
    for (std::size_t i = 0; i < serial->phones.size(); ++i) {
      EXPECT_EQ((*result)->phones[i].symbol, serial->phones[i].symbol);
      EXPECT_DOUBLE_EQ((*result)->phones[i].start, serial->phones[i].start);
    }
  }
}

TEST_F(SharedSample, RecognitionFindsMostWords) {
  auto recognised = recognize_words(audio_);
  ASSERT_FALSE(recognised.empty());
  for (const auto& word : recognised) {
    EXPECT_EQ(word.find('('), std::string::npos) << word;
    EXPECT_NE(word.front(), '<') << word;
    EXPECT_NE(word.front(), '[') << word;
  }
  // The transcript's dictionary words, against the recognised words in order (longest common
  // subsequence).
  std::vector<std::string> reference;
  for (const auto& word : sample_transcript()) {
    if (!word.sounds_like.empty()) continue;
    std::string lower = word.text;
    std::transform(lower.begin(), lower.end(), lower.begin(),
                   [](unsigned char c) { return static_cast<char>(std::tolower(c)); });
    reference.push_back(lower);
  }
  std::vector<std::vector<int>> common(reference.size() + 1,
                                       std::vector<int>(recognised.size() + 1, 0));
  for (std::size_t i = 1; i <= reference.size(); ++i) {
    for (std::size_t j = 1; j <= recognised.size(); ++j) {
      common[i][j] = reference[i - 1] == recognised[j - 1]
                         ? common[i - 1][j - 1] + 1
                         : std::max(common[i - 1][j], common[i][j - 1]);
    }
  }
  const double share =
      static_cast<double>(common.back().back()) / static_cast<double>(reference.size());
  RecordProperty("recognised_share", std::to_string(share));
  EXPECT_GE(share, kMinRecognisedShare);
}

}  // namespace
}  // namespace orate::speech::detail
