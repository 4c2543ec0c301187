#include <algorithm>
#include <span>

#include "orate/text/normalize.hpp"
#include "stages.hpp"

namespace orate::text::detail {

namespace {

bool ends_sentence(char32_t cp) { return cp == '.' || cp == '!' || cp == '?' || cp == '\n'; }

bool breaks_phrase(char32_t cp) {
  switch (cp) {
    case ',': case ';': case ':': case 0x2014: case 0x2013: case 0x2026: case '(': case ')':
      return true;
    default:
      return false;
  }
}

// Opening punctuation belongs to what follows it.
bool opens(char32_t cp) {
  switch (cp) {
    case '"': case 0x201C: case 0x2018: case '(': case '[': case 0x300C: case 0x300E:
    case 0x00BF: case 0x00A1: case '\n':
      return true;
    default:
      return false;
  }
}

bool is_conjunction(const Word& w) {
  static const std::string_view english[] = {
      "and", "but", "or", "so", "because", "although", "though", "while", "whereas", "unless",
      "however", "then", "if", "since", "until", "yet"};
  static const std::string_view mandarin[] = {
      "但是", "可是", "而且", "因为", "所以", "如果", "虽然", "然后", "不过", "或者", "并且",
      "但", "而", "因此", "要是", "即使", "尽管", "于是", "还是"};
  for (auto c : w.han ? std::span<const std::string_view>(mandarin)
                      : std::span<const std::string_view>(english))
    if (w.folded == c) return true;
  return false;
}

// A full stop that follows an abbreviation or an initial ("Dr.", "e.g.", "J.") ends nothing.
bool abbreviation_stop(const Mark& mark, const std::vector<Word>& words) {
  if (mark.cp != '.' || mark.before_word == 0 || mark.before_word >= words.size()) return false;
  const auto& word = words[mark.before_word - 1];
  if (word.end != mark.begin || word.han) return false;
  if (word.folded.size() == 1 && word.folded[0] >= 'a' && word.folded[0] <= 'z' &&
      word.folded != "i")
    return true;
  return !abbreviation_expansion(word.folded).empty();
}

}  // namespace

void build_structure(std::string_view text, const std::vector<Mark>& marks,
                     const TextOptions& options, TextAnalysis& analysis) {
  auto& words = analysis.words;
  const std::size_t n = words.size();
  if (n == 0) return;
  // For each gap k (before word k, 1..n): 0 none, 1 phrase break, 2 sentence break, and where
  // the closing punctuation after word k-1 ends.
  std::vector<int> cut(n + 1, 0);
  std::vector<std::size_t> close_end(n + 1, 0);
  std::vector<int> exclamations(n + 1, 0);
  std::vector<bool> questions(n + 1, false);
  for (std::size_t k = 1; k <= n; ++k) close_end[k] = words[k - 1].end;
  cut[n] = 2;
  bool closed = false;
  std::size_t gap = std::string::npos;
  for (const auto& mark : marks) {
    std::size_t k = mark.before_word;
    if (k == 0) continue;
    if (k != gap) gap = k, closed = false;
    if (opens(mark.cp)) closed = true;  // what follows belongs to the next word
    if (!closed) close_end[k] = std::max(close_end[k], mark.end);
    if (mark.paragraph || (ends_sentence(mark.cp) && !abbreviation_stop(mark, words))) {
      cut[k] = 2;
    } else if (breaks_phrase(mark.cp) && cut[k] < 1) {
      cut[k] = 1;
    }
    if (mark.cp == '!') ++exclamations[k];
    if (mark.cp == '?') questions[k] = true;
  }

  std::size_t sentence_begin = 0;
  for (std::size_t k = 1; k <= n; ++k) {
    if (cut[k] != 2) continue;
    Sentence sentence;
    sentence.first_word = sentence_begin;
    sentence.word_count = k - sentence_begin;
    sentence.begin = words[sentence_begin].begin;
    sentence.end = close_end[k];
    sentence.text = std::string(text.substr(sentence.begin, sentence.end - sentence.begin));
    sentence.exclamations = std::min(exclamations[k], 4);
    const auto& last = words[k - 1].folded;
    sentence.question = questions[k] || last == "吗" || last == "么";
    sentence.first_phrase = analysis.phrases.size();

    // Phrases: punctuation inside the sentence, then conjunctions after enough words.
    std::vector<std::size_t> starts{sentence_begin};
    for (std::size_t w = sentence_begin + 1; w < k; ++w) {
      std::size_t run = w - starts.back();
      bool clause = is_conjunction(words[w]) && run >= options.min_clause_words && k - w >= 3;
      if (cut[w] == 1 || clause) starts.push_back(w);
    }
    starts.push_back(k);
    for (std::size_t s = 0; s + 1 < starts.size(); ++s) {
      std::size_t first = starts[s], stop = starts[s + 1];
      std::size_t count = stop - first;
      std::size_t parts = (count + options.max_phrase_words - 1) / options.max_phrase_words;
      for (std::size_t part = 0; part < parts; ++part) {
        std::size_t a = first + count * part / parts, b = first + count * (part + 1) / parts;
        Phrase phrase;
        phrase.first_word = a;
        phrase.word_count = b - a;
        phrase.begin = words[a].begin;
        phrase.end = b == stop ? close_end[b] : words[b - 1].end;
        phrase.text = std::string(text.substr(phrase.begin, phrase.end - phrase.begin));
        phrase.sentence = analysis.sentences.size();
        for (std::size_t w = a; w < b; ++w) words[w].phrase = analysis.phrases.size();
        analysis.phrases.push_back(std::move(phrase));
      }
    }
    sentence.phrase_count = analysis.phrases.size() - sentence.first_phrase;
    analysis.sentences.push_back(std::move(sentence));
    sentence_begin = k;
  }
}

}  // namespace orate::text::detail
