// Lexicons the text analysis loads from installed packages (tools/setup.sh installs them; CMake
// finds them at configure time): the VADER valence lexicon (npm vader-sentiment) and jieba's
// Mandarin word dictionary (Debian python3-jieba). Each is read once, on first use, and is then
// immutable; the environment variables ORATE_VADER_LEXICON and ORATE_JIEBA_DICT name other files.
//
//   const auto& vader = orate::text::vader_lexicon();
//   if (auto v = vader.valence("happy")) ...            // 2.7 on VADER's -4..4 scale
//   const auto& dict = orate::text::mandarin_dictionary();
#pragma once

#include <cstddef>
#include <filesystem>
#include <memory>
#include <optional>
#include <string>
#include <string_view>
#include <unordered_map>

namespace orate::text {

// Word -> mean valence on VADER's scale [-4, 4]. Keys are lower case.
class ValenceLexicon {
 public:
  // Throws orate::Error naming the file for a missing file or a malformed line (with its number).
  static ValenceLexicon load(const std::filesystem::path& path);
  std::optional<double> valence(std::string_view folded_word) const;
  std::size_t size() const { return valence_.size(); }

 private:
  std::unordered_map<std::string, double> valence_;
};

// Word -> log probability (from corpus frequencies), for dictionary segmentation.
class WordDictionary {
 public:
  static WordDictionary load(const std::filesystem::path& path);
  // log P(word), or nullopt for words not in the dictionary.
  std::optional<double> log_probability(std::string_view word) const;
  double unknown_log_probability() const { return unknown_; }  // a character not in it
  // Words listed with jieba's lowest counts are mostly set phrases ("请坐下", "非常高兴").
  bool rare(double log_probability) const { return log_probability <= rare_; }
  std::size_t max_word_chars() const { return max_chars_; }
  std::size_t size() const { return words_.size(); }

 private:
  std::unique_ptr<std::string> storage_;  // the file's text; keys point into it
  std::unordered_map<std::string_view, double> words_;
  double unknown_ = -20.0;
  double rare_ = -20.0;
  std::size_t max_chars_ = 1;
};

// The installed lexicons, loaded on first call (thread-safe). Throw orate::Error saying what to
// install when the file is missing.
const ValenceLexicon& vader_lexicon();
const WordDictionary& mandarin_dictionary();

// Where they are looked for: the environment variable, else the path CMake found (may be empty).
std::filesystem::path vader_lexicon_path();
std::filesystem::path mandarin_dictionary_path();

}  // namespace orate::text
