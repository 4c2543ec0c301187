#include "orate/speech/phonemes.hpp"

#include "orate/core/strings.hpp"

#include <array>
#include <cctype>
#include <unordered_map>

namespace orate::speech {

namespace {

using enum Viseme;
constexpr auto V = PhonemeClass::vowel;
constexpr auto C = PhonemeClass::consonant;

// The tables read best aligned by hand.
// clang-format off
constexpr std::array kInventory = {
    PhonemeInfo{"SIL", PhonemeClass::silence, silence, "(pause)"},
    // ARPAbet vowels
    PhonemeInfo{"AA", V, open_vowel, "father"},
    PhonemeInfo{"AE", V, open_vowel, "cat"},
    PhonemeInfo{"AH", V, open_vowel, "cut, about"},
    PhonemeInfo{"AO", V, rounded_vowel, "thought"},
    PhonemeInfo{"AW", V, open_vowel, "cow"},
    PhonemeInfo{"AY", V, open_vowel, "hide"},
    PhonemeInfo{"EH", V, mid_vowel, "bed"},
    PhonemeInfo{"ER", V, rhotic, "bird"},
    PhonemeInfo{"EY", V, mid_vowel, "say"},
    PhonemeInfo{"IH", V, close_vowel, "sit"},
    PhonemeInfo{"IY", V, close_vowel, "see"},
    PhonemeInfo{"OW", V, rounded_vowel, "go"},
    PhonemeInfo{"OY", V, rounded_vowel, "boy"},
    PhonemeInfo{"UH", V, rounded_vowel, "book"},
    PhonemeInfo{"UW", V, rounded_vowel, "food"},
    // ARPAbet consonants
    PhonemeInfo{"B", C, bilabial, "be"},
    PhonemeInfo{"CH", C, postalveolar, "cheese"},
    PhonemeInfo{"D", C, alveolar, "dee"},
    PhonemeInfo{"DH", C, dental, "this"},
    PhonemeInfo{"F", C, labiodental, "fee"},
    PhonemeInfo{"G", C, velar, "green"},
    PhonemeInfo{"HH", C, glottal, "he"},
    PhonemeInfo{"JH", C, postalveolar, "gee"},
    PhonemeInfo{"K", C, velar, "key"},
    PhonemeInfo{"L", C, alveolar, "lee"},
    PhonemeInfo{"M", C, bilabial, "me"},
    PhonemeInfo{"N", C, alveolar, "knee"},
    PhonemeInfo{"NG", C, velar, "ping"},
    PhonemeInfo{"P", C, bilabial, "pee"},
    PhonemeInfo{"R", C, rhotic, "read"},
    PhonemeInfo{"S", C, sibilant, "sea"},
    PhonemeInfo{"SH", C, postalveolar, "she"},
    PhonemeInfo{"T", C, alveolar, "tea"},
    PhonemeInfo{"TH", C, dental, "theta"},
    PhonemeInfo{"V", C, labiodental, "vee"},
    PhonemeInfo{"W", C, rounded_vowel, "we"},
    PhonemeInfo{"Y", C, palatal, "yield"},
    PhonemeInfo{"Z", C, sibilant, "zee"},
    PhonemeInfo{"ZH", C, postalveolar, "seizure"},
    // Extensions for sounds English lacks
    PhonemeInfo{"TS", C, sibilant, "Mandarin c, German z"},
    PhonemeInfo{"DZ", C, sibilant, "Mandarin z"},
    PhonemeInfo{"KH", C, velar, "Mandarin h, German ach"},
    PhonemeInfo{"UE", V, rounded_vowel, "Mandarin yu, German ü"},
    PhonemeInfo{"OE", V, rounded_vowel, "German ö, French eu"},
};

struct EspeakEntry {
  std::string_view mnemonic;
  std::array<std::string_view, 3> symbols;  // up to three canonical phonemes, empty-terminated
};

// espeak-ng's English phoneme mnemonics (en-us). Variants with digits or '#' fall back to the
// base name through strip_variant().
constexpr EspeakEntry kEnglish[] = {
    {"a", {"AE"}},      {"aa", {"AA"}},     {"A:", {"AA"}},     {"A@", {"AA", "R"}},
    {"A", {"AA"}},      {"@", {"AH"}},      {"@L", {"AH", "L"}}, {"3", {"ER"}},
    {"3:", {"ER"}},     {"e", {"EH"}},      {"E", {"EH"}},      {"e@", {"EH", "R"}},
    {"eI", {"EY"}},     {"i", {"IY"}},      {"i:", {"IY"}},     {"i@", {"IY", "AH"}},
    {"I", {"IH"}},      {"I#", {"IH"}},     {"0", {"AA"}},      {"O", {"AO"}},
    {"O:", {"AO"}},     {"O@", {"AO", "R"}}, {"o@", {"AO", "R"}}, {"oU", {"OW"}},
    {"OI", {"OY"}},     {"aI", {"AY"}},     {"aI@", {"AY", "ER"}}, {"aU", {"AW"}},
    {"aU@", {"AW", "ER"}}, {"u:", {"UW"}},  {"U", {"UH"}},      {"U@", {"UH", "R"}},
    {"V", {"AH"}},      {"p", {"P"}},       {"b", {"B"}},       {"t", {"T"}},
    {"d", {"D"}},       {"k", {"K"}},       {"g", {"G"}},       {"f", {"F"}},
    {"v", {"V"}},       {"T", {"TH"}},      {"D", {"DH"}},      {"s", {"S"}},
    {"z", {"Z"}},       {"S", {"SH"}},      {"Z", {"ZH"}},      {"tS", {"CH"}},
    {"dZ", {"JH"}},     {"m", {"M"}},       {"n", {"N"}},       {"N", {"NG"}},
    {"l", {"L"}},       {"r", {"R"}},       {"w", {"W"}},       {"j", {"Y"}},
    {"h", {"HH"}},      {"?", {"T"}},       {"x", {"KH"}},      {"*", {"T"}},
};

// espeak-ng's Mandarin mnemonics (as the cmn-Latn-pinyin voice emits them). Aspiration and
// retroflexion do not change the mouth shape enough to need symbols of their own.
constexpr EspeakEntry kMandarin[] = {
    {"p", {"B"}},        {"ph", {"P"}},       {"m", {"M"}},        {"f", {"F"}},
    {"t", {"D"}},        {"th", {"T"}},       {"n", {"N"}},        {"l", {"L"}},
    {"k", {"G"}},        {"kh", {"K"}},       {"X", {"KH"}},       {"x", {"KH"}},
    {"tS;", {"JH"}},     {"tS;h", {"CH"}},    {"S;", {"SH"}},      {"ts.", {"JH"}},
    {"ts.h", {"CH"}},    {"s.", {"SH"}},      {"z.", {"ZH"}},      {"ts", {"DZ"}},
    {"tsh", {"TS"}},     {"s", {"S"}},        {"w", {"W"}},        {"j", {"Y"}},
    {"N", {"NG"}},       {"a", {"AA"}},       {"A", {"AA"}},       {"o", {"AO"}},
    {"o-", {"AO"}},      {"@", {"AH"}},       {"@r", {"ER"}},      {"i", {"IY"}},
    {"i.", {"IH"}},      {"i[", {"IH"}},      {"u", {"UW"}},       {"y", {"UE"}},
    {"yu", {"UE"}},      {"yi", {"UE"}},      {"ai", {"AY"}},      {"ei", {"EY"}},
    {"Au", {"AW"}},      {"ou", {"OW"}},      {"ong", {"UH", "NG"}}, {"iA", {"Y", "AA"}},
    {"iE", {"Y", "EH"}}, {"iou", {"Y", "OW"}}, {"io", {"Y", "AO"}},  {"ua", {"W", "AA"}},
    {"uo", {"W", "AO"}}, {"uai", {"W", "AY"}}, {"uei", {"W", "EY"}}, {"u@", {"W", "AH"}},
    {"yE", {"UE", "EH"}}, {"y&", {"UE", "AE"}}, {"y@", {"UE", "AH"}}, {"&", {"AE"}},
    {"e", {"EH"}},       {"E", {"EH"}},       {"r", {"R"}},
};

// Generic IPA-like mnemonics shared by most espeak languages, used after the language table.
constexpr EspeakEntry kGeneric[] = {
    {"a", {"AA"}},   {"a:", {"AA"}},  {"A", {"AA"}},   {"e", {"EY"}},   {"e:", {"EY"}},
    {"E", {"EH"}},   {"E:", {"EH"}},  {"i", {"IY"}},   {"i:", {"IY"}},  {"I", {"IH"}},
    {"o", {"OW"}},   {"o:", {"OW"}},  {"O", {"AO"}},   {"O:", {"AO"}},  {"u", {"UW"}},
    {"u:", {"UW"}},  {"U", {"UH"}},   {"y", {"UE"}},   {"y:", {"UE"}},  {"Y", {"UE"}},
    {"2", {"OE"}},   {"2:", {"OE"}},  {"9", {"OE"}},   {"@", {"AH"}},   {"V", {"AH"}},
    {"3", {"ER"}},   {"aI", {"AY"}},  {"aU", {"AW"}},  {"OY", {"OY"}},  {"OI", {"OY"}},
    {"eI", {"EY"}},  {"oU", {"OW"}},  {"p", {"P"}},    {"b", {"B"}},    {"t", {"T"}},
    {"d", {"D"}},    {"k", {"K"}},    {"g", {"G"}},    {"f", {"F"}},    {"v", {"V"}},
    {"T", {"TH"}},   {"D", {"DH"}},   {"s", {"S"}},    {"z", {"Z"}},    {"S", {"SH"}},
    {"Z", {"ZH"}},   {"tS", {"CH"}},  {"dZ", {"JH"}},  {"ts", {"TS"}},  {"dz", {"DZ"}},
    {"m", {"M"}},    {"n", {"N"}},    {"N", {"NG"}},   {"n^", {"N", "Y"}}, {"l", {"L"}},
    {"l^", {"L", "Y"}}, {"r", {"R"}}, {"R", {"R"}},   {"w", {"W"}},    {"j", {"Y"}},
    {"h", {"HH"}},   {"x", {"KH"}},   {"X", {"KH"}},   {"C", {"SH"}},   {"J", {"Y"}},
    {"B", {"V"}},    {"Q", {"G"}},    {"c", {"K"}},    {"?", {"T"}},    {"pf", {"P", "F"}},
};

// clang-format on

using Table = std::unordered_map<std::string_view, const EspeakEntry*>;

template <std::size_t N>
Table make_table(const EspeakEntry (&entries)[N]) {
  Table table;
  for (const auto& entry : entries) table.emplace(entry.mnemonic, &entry);
  return table;
}

const Table& english_table() {
  static const Table table = make_table(kEnglish);
  return table;
}
const Table& mandarin_table() {
  static const Table table = make_table(kMandarin);
  return table;
}
const Table& generic_table() {
  static const Table table = make_table(kGeneric);
  return table;
}

bool is_pseudo_phoneme(std::string_view m) {
  return m.empty() || m.front() == '_' || m.front() == '(' || m == ";" || m == "'" || m == "," ||
         m == "%" || m == "=" || m == "|" || m == "||";
}

// espeak marks variants of a phoneme with trailing digits, '#', '-', '/' and '~' (t#, @2, n-, l/).
std::string_view strip_variant(std::string_view m) {
  while (m.size() > 1) {
    char c = m.back();
    if (std::isdigit(static_cast<unsigned char>(c)) || c == '#' || c == '-' || c == '/' ||
        c == '~' || c == '`' || c == '.' || c == '^' || c == ';') {
      m.remove_suffix(1);
    } else {
      break;
    }
  }
  return m;
}

std::vector<std::string_view> symbols_of(const EspeakEntry& entry) {
  std::vector<std::string_view> out;
  for (auto symbol : entry.symbols) {
    if (!symbol.empty()) out.push_back(symbol);
  }
  return out;
}

}  // namespace

std::string_view to_string(Viseme viseme) {
  switch (viseme) {
    case silence:
      return "silence";
    case bilabial:
      return "bilabial";
    case labiodental:
      return "labiodental";
    case dental:
      return "dental";
    case alveolar:
      return "alveolar";
    case sibilant:
      return "sibilant";
    case postalveolar:
      return "postalveolar";
    case velar:
      return "velar";
    case glottal:
      return "glottal";
    case rhotic:
      return "rhotic";
    case palatal:
      return "palatal";
    case rounded_vowel:
      return "rounded_vowel";
    case open_vowel:
      return "open_vowel";
    case mid_vowel:
      return "mid_vowel";
    case close_vowel:
      return "close_vowel";
  }
  return "silence";
}

std::span<const PhonemeInfo> phoneme_inventory() {
  return kInventory;
}

const PhonemeInfo* find_phoneme(std::string_view symbol) {
  for (const auto& info : kInventory) {
    if (info.symbol == symbol) return &info;
  }
  return nullptr;
}

Viseme viseme_of(std::string_view symbol) {
  const auto* info = find_phoneme(symbol);
  return info ? info->viseme : silence;
}

std::vector<std::string_view> from_espeak(std::string_view mnemonic, std::string_view language) {
  if (is_pseudo_phoneme(mnemonic)) return {};
  const Table* specific = nullptr;
  if (language.starts_with("en")) specific = &english_table();
  if (language.starts_with("cmn") || language.starts_with("zh") || language == "yue" ||
      language == "hak")
    specific = &mandarin_table();
  for (auto candidate : {mnemonic, strip_variant(mnemonic)}) {
    for (const Table* table : {specific, &generic_table()}) {
      if (!table) continue;
      if (auto it = table->find(candidate); it != table->end()) return symbols_of(*it->second);
    }
  }
  // Last resort: the first character's generic mapping (espeak's multi-character names start
  // with their base sound), else a neutral vowel so no phoneme time is lost.
  if (auto it = generic_table().find(mnemonic.substr(0, 1)); it != generic_table().end())
    return symbols_of(*it->second);
  return {"AH"};
}

ArpabetPhone parse_arpabet(std::string_view phone) {
  ArpabetPhone out;
  if (!phone.empty() && std::isdigit(static_cast<unsigned char>(phone.back()))) {
    out.stress = phone.back() - '0';
    phone.remove_suffix(1);
  }
  out.symbol = ascii_upper(phone);
  return out;
}

}  // namespace orate::speech
