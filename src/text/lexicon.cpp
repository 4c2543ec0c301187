#include "orate/text/lexicon.hpp"

#include <cmath>
#include <cstdlib>
#include <fstream>
#include <mutex>
#include <sstream>

#include "orate/core/error.hpp"
#include "orate/core/utf8.hpp"

namespace orate::text {

namespace {

std::string read_lexicon(const std::filesystem::path& path, std::string_view what,
                         std::string_view install) {
  std::ifstream in(path, std::ios::binary);
  if (path.empty() || !in)
    fail("{} not found{}{} ({})", what, path.empty() ? "" : ": ", path.string(), install);
  std::ostringstream buffer;
  buffer << in.rdbuf();
  return buffer.str();
}

std::filesystem::path configured(const char* variable, const char* built_in) {
  if (const char* env = std::getenv(variable); env && *env) return env;
  return built_in;
}

constexpr std::string_view kVaderInstall =
    "run tools/setup.sh, which installs npm vader-sentiment, or set ORATE_VADER_LEXICON";
constexpr std::string_view kJiebaInstall =
    "run tools/setup.sh or apt-get install python3-jieba, or set ORATE_JIEBA_DICT";

}  // namespace

ValenceLexicon ValenceLexicon::load(const std::filesystem::path& path) {
  auto text = read_lexicon(path, "VADER lexicon", kVaderInstall);
  ValenceLexicon lexicon;
  std::size_t line_number = 0;
  std::istringstream lines(text);
  std::string line;
  while (std::getline(lines, line)) {
    ++line_number;
    if (line.empty() || line == "\r") continue;
    auto tab = line.find('\t');
    if (tab == std::string::npos || tab == 0)
      fail("{}: line {}: expected 'word<TAB>valence'", path.string(), line_number);
    auto end = line.find('\t', tab + 1);
    std::string number = line.substr(tab + 1, end == std::string::npos ? end : end - tab - 1);
    char* stop = nullptr;
    double valence = std::strtod(number.c_str(), &stop);
    if (stop == number.c_str() || !std::isfinite(valence) || valence < -4.5 || valence > 4.5)
      fail("{}: line {}: valence '{}' is not a number in [-4, 4]", path.string(), line_number,
           number);
    lexicon.valence_[line.substr(0, tab)] = valence;
  }
  if (lexicon.valence_.empty()) fail("{}: the VADER lexicon is empty", path.string());
  return lexicon;
}

std::optional<double> ValenceLexicon::valence(std::string_view folded_word) const {
  auto it = valence_.find(std::string(folded_word));
  if (it == valence_.end()) return std::nullopt;
  return it->second;
}

WordDictionary WordDictionary::load(const std::filesystem::path& path) {
  WordDictionary dict;
  dict.storage_ = std::make_unique<std::string>(
      read_lexicon(path, "Mandarin word dictionary", kJiebaInstall));
  std::string_view text = *dict.storage_;
  if (auto bad = utf8::first_invalid(text)) fail("{}: invalid UTF-8 at byte {}", path.string(), *bad);
  std::vector<std::pair<std::string_view, double>> counts;
  double total = 0.0;
  std::size_t line_number = 0;
  for (std::size_t pos = 0; pos < text.size();) {
    auto eol = text.find('\n', pos);
    if (eol == std::string_view::npos) eol = text.size();
    auto line = text.substr(pos, eol - pos);
    pos = eol + 1;
    ++line_number;
    if (line.empty()) continue;
    // "word frequency [part-of-speech]"
    auto space = line.find(' ');
    if (space == std::string_view::npos || space == 0)
      fail("{}: line {}: expected 'word frequency'", path.string(), line_number);
    auto word = line.substr(0, space);
    auto rest = line.substr(space + 1);
    double frequency = 0.0;
    for (char c : rest) {
      if (c < '0' || c > '9') break;
      frequency = frequency * 10 + (c - '0');
    }
    if (frequency <= 0.0) continue;
    // Only words of Han characters matter for segmentation.
    if (!utf8::is_cjk(utf8::decode(word.substr(0, std::min<std::size_t>(word.size(), 4))).front().value))
      continue;
    counts.emplace_back(word, frequency);
    total += frequency;
  }
  if (counts.empty()) fail("{}: the dictionary has no Mandarin words", path.string());
  dict.words_.reserve(counts.size());
  const double log_total = std::log(total);
  for (auto [word, frequency] : counts) {
    dict.words_[word] = std::log(frequency) - log_total;
    dict.max_chars_ = std::max(dict.max_chars_, utf8::decode(word).size());
  }
  dict.unknown_ = std::log(0.5) - log_total;  // rarer than any listed word
  dict.rare_ = std::log(10.0) - log_total;
  return dict;
}

std::optional<double> WordDictionary::log_probability(std::string_view word) const {
  auto it = words_.find(word);
  if (it == words_.end()) return std::nullopt;
  return it->second;
}

std::filesystem::path vader_lexicon_path() {
  return configured("ORATE_VADER_LEXICON", ORATE_VADER_LEXICON_PATH);
}
std::filesystem::path mandarin_dictionary_path() {
  return configured("ORATE_JIEBA_DICT", ORATE_JIEBA_DICT_PATH);
}

// Loaded once and never changed: a cache of installed data, not state between calls.
const ValenceLexicon& vader_lexicon() {
  static const ValenceLexicon lexicon = ValenceLexicon::load(vader_lexicon_path());
  return lexicon;
}

const WordDictionary& mandarin_dictionary() {
  static const WordDictionary dict = WordDictionary::load(mandarin_dictionary_path());
  return dict;
}

}  // namespace orate::text
