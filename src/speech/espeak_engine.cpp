#include "espeak_engine.hpp"

#include <espeak-ng/speak_lib.h>

#include <algorithm>
#include <cstring>
#include <filesystem>
#include <mutex>

#include "orate/core/error.hpp"
#include "orate/core/utf8.hpp"

namespace orate::speech::detail {

namespace {

std::mutex& espeak_mutex() {
  static std::mutex mutex;
  return mutex;
}

struct Engine {
  int sample_rate = 0;
  std::string data_path;
  std::vector<std::string> languages;
  std::vector<std::string> variants;
};

// Collects samples and events of one synthesis; espeak calls back on the calling thread.
struct Collector {
  EspeakOutput* output = nullptr;
  std::vector<std::size_t> code_point_of_byte;  // espeak reports positions in characters
};

int synth_callback(short* samples, int count, espeak_EVENT* events) {
  auto* collector = static_cast<Collector*>(events->user_data);
  if (!collector) return 0;
  auto& out = *collector->output;
  if (samples && count > 0) out.samples.insert(out.samples.end(), samples, samples + count);
  for (auto* ev = events; ev->type != espeakEVENT_LIST_TERMINATED; ++ev) {
    EspeakEvent event{};
    // audio_position is in ms; convert at the engine's rate.
    event.sample =
        static_cast<int>(static_cast<long long>(ev->audio_position) * out.sample_rate / 1000);
    event.text_position = std::max(0, ev->text_position - 1);
    event.length = ev->length;
    switch (ev->type) {
      case espeakEVENT_WORD:
        event.kind = EspeakEvent::Kind::word;
        break;
      case espeakEVENT_PHONEME: {
        event.kind = EspeakEvent::Kind::phoneme;
        char name[9] = {};
        std::memcpy(name, ev->id.string, 8);
        event.mnemonic = name;
        break;
      }
      case espeakEVENT_END:
      case espeakEVENT_MSG_TERMINATED:
        event.kind = EspeakEvent::Kind::end;
        break;
      default:
        continue;
    }
    out.events.push_back(std::move(event));
  }
  return 0;
}

Engine& engine() {
  static Engine instance = [] {
    Engine e;
    const char* path = nullptr;
    e.sample_rate = espeak_Initialize(AUDIO_OUTPUT_SYNCHRONOUS, 0, nullptr,
                                      espeakINITIALIZE_PHONEME_EVENTS | espeakINITIALIZE_DONT_EXIT);
    if (e.sample_rate <= 0) fail("espeak-ng: cannot initialise (is espeak-ng-data installed?)");
    espeak_Info(&path);
    if (path) e.data_path = path;
    espeak_SetSynthCallback(synth_callback);
    for (const espeak_VOICE** v = espeak_ListVoices(nullptr); v && *v; ++v) {
      // languages: a list of (priority byte, zero-terminated name) pairs, ended by a zero byte.
      for (const char* lang = (*v)->languages; lang && *lang;) {
        ++lang;  // skip priority
        e.languages.emplace_back(lang);
        lang += std::strlen(lang) + 1;
      }
    }
    std::sort(e.languages.begin(), e.languages.end());
    e.languages.erase(std::unique(e.languages.begin(), e.languages.end()), e.languages.end());
    std::error_code ec;
    for (const auto& entry : std::filesystem::directory_iterator(
             std::filesystem::path(e.data_path) / "voices" / "!v", ec)) {
      if (entry.is_regular_file()) e.variants.push_back(entry.path().filename().string());
    }
    std::sort(e.variants.begin(), e.variants.end());
    return e;
  }();
  return instance;
}

// espeak 1.51's `cmn` voice turns ideographs into tone-numbered pinyin and then reads that as
// English ("ni3" -> "nithree"); the pinyin voice reads the same pinyin correctly.
std::string voice_for(const std::string& language) {
  if (language == "cmn" || language == "zh" || language == "zh-cmn") return "cmn-latn-pinyin";
  return language;
}

void select_voice(Engine& e, const std::string& language, const std::string& variant) {
  if (!std::binary_search(e.languages.begin(), e.languages.end(), language))
    fail("unknown language '{}' (orate tts --list-languages shows the {} available)", language,
         e.languages.size());
  std::string name = voice_for(language);
  if (!variant.empty()) {
    if (!std::binary_search(e.variants.begin(), e.variants.end(), variant))
      fail("unknown voice '{}' (orate tts --list-voices shows the {} available)", variant,
           e.variants.size());
    name += "+" + variant;
  }
  if (espeak_SetVoiceByName(name.c_str()) != EE_OK)
    fail("espeak-ng: cannot select voice '{}'", name);
}

}  // namespace

std::vector<std::string> espeak_languages() {
  std::lock_guard lock(espeak_mutex());
  return engine().languages;
}

std::vector<std::string> espeak_variants() {
  std::lock_guard lock(espeak_mutex());
  return engine().variants;
}

EspeakOutput espeak_synthesize(std::string_view text, const std::string& language,
                               const std::string& variant, int rate_wpm, int pitch) {
  std::lock_guard lock(espeak_mutex());
  auto& e = engine();
  select_voice(e, language, variant);
  espeak_SetParameter(espeakRATE, rate_wpm, 0);
  espeak_SetParameter(espeakPITCH, pitch, 0);
  EspeakOutput output;
  output.sample_rate = e.sample_rate;
  Collector collector{&output, {}};
  std::string buffer(text);
  auto status = espeak_Synth(buffer.c_str(), buffer.size() + 1, 0, POS_CHARACTER, 0,
                             espeakCHARS_UTF8, nullptr, &collector);
  if (status != EE_OK) fail("espeak-ng: synthesis failed (error {})", static_cast<int>(status));
  espeak_Synchronize();
  return output;
}

std::vector<std::vector<EspeakPhone>> espeak_phonemize(std::string_view text,
                                                       const std::string& language) {
  std::lock_guard lock(espeak_mutex());
  auto& e = engine();
  select_voice(e, language, "");
  std::vector<std::vector<EspeakPhone>> words;
  std::string buffer(text);
  const void* cursor = buffer.c_str();
  while (cursor) {
    // Phoneme names separated by spaces, words by two spaces; ' and , mark stress.
    const char* result = espeak_TextToPhonemes(&cursor, espeakCHARS_UTF8, ' ' << 8);
    if (!result) break;
    std::string_view rest(result);
    std::vector<EspeakPhone> word;
    int pending_stress = -1;
    auto flush_word = [&] {
      if (!word.empty()) words.push_back(std::move(word));
      word.clear();
    };
    std::size_t i = 0;
    while (i <= rest.size()) {
      std::size_t j = rest.find(' ', i);
      if (j == std::string_view::npos) j = rest.size();
      std::string_view name = rest.substr(i, j - i);
      if (name.empty()) {
        flush_word();
      } else {
        while (!name.empty() && (name.front() == '\'' || name.front() == ',')) {
          pending_stress = name.front() == '\'' ? 1 : 2;
          name.remove_prefix(1);
        }
        if (!name.empty()) {
          word.push_back({std::string(name), pending_stress});
          pending_stress = -1;
        }
      }
      i = j + 1;
    }
    flush_word();
  }
  return words;
}

}  // namespace orate::speech::detail
