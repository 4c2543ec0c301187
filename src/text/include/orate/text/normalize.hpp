// Normalisation of single words: case and width folding, numbers, ordinals and abbreviations to
// the words a listener hears. The analysis looks words up by these forms; offsets stay those of
// the written word.
//
//   orate::text::fold("ＨＥＬＬＯ’s")      // "hello's"
//   orate::text::spoken_form("3")          // "three";  "2nd" -> "second";  "Dr." -> "doctor"
//   orate::text::number_value("1,000")     // 1000;  number_value("第三") -> 3 (ordinal)
#pragma once

#include <optional>
#include <string>
#include <string_view>

namespace orate::text {

// Lower-case (ASCII and Latin-1 letters), full-width ASCII to ASCII, typographic apostrophes to '.
std::string fold(std::string_view word);

struct NumberValue {
  long long value = 0;
  bool ordinal = false;  // "3rd", "third", "第三"
};
// Integers written in digits ("3", "1,000", full-width "３"), English number words up to the
// billions ("three", "twenty-one", "third"), digit ordinals ("2nd") and Mandarin numerals
// ("三", "两", "十三", "第三"). Decimals and other words give nothing.
std::optional<NumberValue> number_value(std::string_view word);

// "twenty-one", "one thousand two hundred"; ordinal: "twenty-first". n in [0, 10^12).
std::string number_to_words(long long n, bool ordinal = false);

// Abbreviations whose full stop does not end a sentence ("Mr.", "e.g.", "etc."), by their
// folded letters without the final stop ("mr", "e.g", "etc"). The expansion, or empty.
std::string_view abbreviation_expansion(std::string_view folded);

// What the word reads as: numbers and ordinals in words, known abbreviations expanded, else the
// folded word.
std::string spoken_form(std::string_view word);

}  // namespace orate::text
