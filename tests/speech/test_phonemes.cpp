#include <gtest/gtest.h>

#include <set>

#include "orate/speech/phonemes.hpp"

namespace orate::speech {
namespace {

TEST(Inventory, HasTheArpabetSetAndUniqueSymbols) {
  std::set<std::string_view> symbols;
  for (const auto& info : phoneme_inventory()) EXPECT_TRUE(symbols.insert(info.symbol).second);
  for (auto s : {"AA", "AE", "AH", "AO", "AW", "AY", "B", "CH", "D", "DH", "EH", "ER", "EY", "F",
                 "G",  "HH", "IH", "IY", "JH", "K",  "L", "M",  "N", "NG", "OW", "OY", "P",  "R",
                 "S",  "SH", "T",  "TH", "UH", "UW", "V", "W",  "Y", "Z",  "ZH", "SIL"})
    EXPECT_TRUE(symbols.count(s)) << s;
}

TEST(Inventory, VisemeClasses) {
  EXPECT_EQ(viseme_of("P"), Viseme::bilabial);
  EXPECT_EQ(viseme_of("M"), Viseme::bilabial);
  EXPECT_EQ(viseme_of("F"), Viseme::labiodental);
  EXPECT_EQ(viseme_of("TH"), Viseme::dental);
  EXPECT_EQ(viseme_of("SH"), Viseme::postalveolar);
  EXPECT_EQ(viseme_of("K"), Viseme::velar);
  EXPECT_EQ(viseme_of("UW"), Viseme::rounded_vowel);
  EXPECT_EQ(viseme_of("W"), Viseme::rounded_vowel);
  EXPECT_EQ(viseme_of("AA"), Viseme::open_vowel);
  EXPECT_EQ(viseme_of("SIL"), Viseme::silence);
  EXPECT_EQ(viseme_of("nonsense"), Viseme::silence);
  EXPECT_EQ(to_string(Viseme::postalveolar), "postalveolar");
}

TEST(FromEspeak, EnglishMnemonics) {
  using V = std::vector<std::string_view>;
  EXPECT_EQ(from_espeak("tS", "en-us"), V{"CH"});
  EXPECT_EQ(from_espeak("dZ", "en-us"), V{"JH"});
  EXPECT_EQ(from_espeak("aI", "en-us"), V{"AY"});
  EXPECT_EQ(from_espeak("@2", "en-us"), V{"AH"});  // variant digit stripped
  EXPECT_EQ(from_espeak("t#", "en-us"), V{"T"});   // flapped t
  EXPECT_EQ(from_espeak("A@", "en-us"), (V{"AA", "R"}));
  EXPECT_EQ(from_espeak("D", "en-us"), V{"DH"});
}

TEST(FromEspeak, PseudoPhonemesAreDropped) {
  for (auto m : {"_", "_:", "_|", ";", "(en)", "(cmn)"})
    EXPECT_TRUE(from_espeak(m, "en-us").empty()) << m;
}

TEST(FromEspeak, MandarinMnemonics) {
  using V = std::vector<std::string_view>;
  EXPECT_EQ(from_espeak("p", "cmn"), V{"B"});  // unaspirated b
  EXPECT_EQ(from_espeak("ph", "cmn"), V{"P"});
  EXPECT_EQ(from_espeak("ts.h", "cmn"), V{"CH"});
  EXPECT_EQ(from_espeak("tsh", "cmn"), V{"TS"});
  EXPECT_EQ(from_espeak("X", "cmn"), V{"KH"});
  EXPECT_EQ(from_espeak("y", "cmn"), V{"UE"});
  EXPECT_EQ(from_espeak("iou", "cmn"), (V{"Y", "OW"}));
}

TEST(FromEspeak, EveryResultIsInTheInventory) {
  for (auto m : {"a", "E", "x", "C", "R", "y:", "2", "zzz", "Q"}) {
    for (auto lang : {"en-us", "de", "fr", "cmn"}) {
      for (auto s : from_espeak(m, lang)) EXPECT_NE(find_phoneme(s), nullptr) << m << " " << s;
    }
  }
}

TEST(Arpabet, StressDigitIsSplit) {
  auto p = parse_arpabet("ah0");
  EXPECT_EQ(p.symbol, "AH");
  EXPECT_EQ(p.stress, 0);
  EXPECT_EQ(parse_arpabet("OW1").stress, 1);
  EXPECT_EQ(parse_arpabet("K").stress, -1);
}

}  // namespace
}  // namespace orate::speech

#include <fstream>
#include <sstream>

namespace orate::speech {
namespace {

TEST(Inventory, DocsListEverySymbol) {
  std::ifstream in(std::string(ORATE_SOURCE_DIR) + "/docs/phonemes.md");
  ASSERT_TRUE(in) << "docs/phonemes.md missing";
  std::stringstream doc;
  doc << in.rdbuf();
  auto class_name = [](PhonemeClass c) {
    return c == PhonemeClass::vowel       ? "vowel"
           : c == PhonemeClass::consonant ? "consonant"
                                          : "silence";
  };
  for (const auto& info : phoneme_inventory()) {
    std::string row = "| " + std::string(info.symbol) + " | " + class_name(info.phoneme_class) +
                      " | " + std::string(to_string(info.viseme)) + " | ";
    EXPECT_NE(doc.str().find(row), std::string::npos) << "docs/phonemes.md lacks the row " << row;
  }
}

}  // namespace
}  // namespace orate::speech
