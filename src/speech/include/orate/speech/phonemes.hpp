// The project's canonical phoneme inventory and viseme classes.
//
//   const auto* info = orate::speech::find_phoneme("B");     // ARPAbet-like symbols
//   if (info && info->viseme == orate::speech::Viseme::bilabial) close_lips();
//   auto symbols = orate::speech::from_espeak("tS", "en-us");  // {"CH"}
//
// English uses the 39 ARPAbet phonemes of the CMU dictionary (without stress digits; stress is a
// separate field). A few symbols extend it for sounds English lacks (Mandarin and other espeak
// languages): TS, DZ, KH, UE, OE. Silence is SIL. docs/phonemes.md lists every symbol.
#pragma once

#include <span>
#include <string>
#include <string_view>
#include <vector>

namespace orate::speech {

// Where the mouth is during a phoneme; what the face stage keys its shapes on.
enum class Viseme {
  silence,
  bilabial,       // p b m: lips closed
  labiodental,    // f v: lower lip to upper teeth
  dental,         // th dh: tongue between the teeth
  alveolar,       // t d n l: tongue tip on the ridge, jaw nearly closed
  sibilant,       // s z ts dz: teeth close, lips spread
  postalveolar,   // sh zh ch jh: lips slightly protruded
  velar,          // k g ng kh: back of the tongue, jaw mid
  glottal,        // hh: mouth follows the next vowel
  rhotic,         // r er: lips slightly rounded
  palatal,        // y: spread, close
  rounded_vowel,  // uw uh ow ao oy w ue oe: lips rounded
  open_vowel,     // aa ae ah aw ay: jaw open
  mid_vowel,      // eh ey: jaw half open, lips neutral
  close_vowel,    // iy ih: jaw nearly closed, lips spread
};

std::string_view to_string(Viseme viseme);
inline constexpr int kVisemeCount = 15;

enum class PhonemeClass { silence, vowel, consonant };

struct PhonemeInfo {
  std::string_view symbol;
  PhonemeClass phoneme_class;
  Viseme viseme;
  std::string_view example;  // a word with the sound, for docs
};

inline constexpr std::string_view kSilence = "SIL";

std::span<const PhonemeInfo> phoneme_inventory();
const PhonemeInfo* find_phoneme(std::string_view symbol);  // nullptr when not in the inventory
Viseme viseme_of(std::string_view symbol);                 // silence for unknown symbols

// Canonical symbols for one espeak phoneme mnemonic (as espeak's phoneme events give them) in the
// given espeak language. Pseudo-phonemes (pauses "_", "_:", "_|", syllable marks ";", language
// switches "(en)") give an empty list; a pause of its own is reported by the caller as SIL.
// Unknown mnemonics fall back by stripping espeak's variant marks (digits, '#', '-', ';').
std::vector<std::string_view> from_espeak(std::string_view mnemonic, std::string_view language);

// A CMU-dictionary phone with its stress digit ("AH0") split into symbol and stress (-1 if none).
struct ArpabetPhone {
  std::string symbol;
  int stress = -1;
};
ArpabetPhone parse_arpabet(std::string_view phone);

}  // namespace orate::speech
