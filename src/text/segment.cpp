#include "segment.hpp"

#include <limits>
#include <unordered_set>

#include "orate/core/utf8.hpp"
#include "orate/text/lexicon.hpp"
#include "orate/text/normalize.hpp"
#include "orate/text/tokenize.hpp"
#include "tables.hpp"

namespace orate::text::detail {

namespace {

bool all_caps(std::string_view word) {
  int letters = 0;
  for (char c : word) {
    if (c >= 'a' && c <= 'z') return false;
    if (c >= 'A' && c <= 'Z') ++letters;
  }
  return letters >= 2;
}

char32_t fold_mark(char32_t cp) {
  if (cp >= 0xFF01 && cp <= 0xFF5E) return cp - 0xFEE0;
  switch (cp) {
    case 0x3002: return '.';   // 。
    case 0x3001: return ',';   // 、
    case 0x2026: return 0x2026;
    default: return cp;
  }
}

Word make_word(std::string_view text, std::size_t begin, std::size_t end, bool han) {
  Word word;
  word.text = std::string(text.substr(begin, end - begin));
  word.folded = fold(word.text);
  word.begin = begin;
  word.end = end;
  word.han = han;
  word.all_caps = !han && all_caps(word.text);
  if (auto n = number_value(word.text)) {
    word.number = n->value;
    word.ordinal = n->ordinal;
  }
  return word;
}

// Every Mandarin key of the project's own lexicons.
const std::unordered_set<std::string_view>& own_vocabulary() {
  static const std::unordered_set<std::string_view> vocabulary = [] {
    std::unordered_set<std::string_view> out;
    for (const auto& e : mandarin_semantic_entries()) out.insert(e.key);
    for (const auto& e : mandarin_emotion_entries()) out.insert(e.key);
    for (const auto& e : mandarin_boosters()) out.insert(e.key);
    for (auto lists : {mandarin_negators(), mandarin_contrasts(), mandarin_emphasis_words()})
      for (auto key : lists) out.insert(key);
    return out;
  }();
  return vocabulary;
}

// jieba lists many set phrases with its lowest count ("请坐下", "非常高兴", "气死我了"); the
// lexicons know their parts. Such a word is cut at the longest pieces of two or more characters
// the lexicons know; what is left stays a dictionary word or falls into characters.
std::vector<std::size_t> resplit(std::string_view word) {
  const auto& vocabulary = own_vocabulary();
  const auto& dict = mandarin_dictionary();
  auto cps = utf8::decode(word);
  const std::size_t n = cps.size();
  auto byte_at = [&](std::size_t i) { return i < n ? cps[i].offset : word.size(); };
  auto piece = [&](std::size_t a, std::size_t b) { return word.substr(byte_at(a), byte_at(b) - byte_at(a)); };
  std::vector<std::size_t> cuts{0};
  std::size_t plain_from = 0;  // start of the current run of unknown characters
  std::vector<std::pair<std::size_t, std::size_t>> pieces;  // [a, b) in characters
  for (std::size_t i = 0; i < n;) {
    std::size_t best = 0;
    for (std::size_t j = n; j >= i + 2; --j) {
      if (vocabulary.contains(piece(i, j))) {
        best = j;
        break;
      }
    }
    if (!best) {
      ++i;
      continue;
    }
    if (plain_from < i) pieces.emplace_back(plain_from, i);
    pieces.emplace_back(i, best);
    i = plain_from = best;
  }
  if (pieces.empty()) return {word.size()};
  if (plain_from < n) pieces.emplace_back(plain_from, n);
  std::vector<std::size_t> lengths;
  for (auto [a, b] : pieces) {
    auto text = piece(a, b);
    if (b - a == 1 || vocabulary.contains(text) || dict.log_probability(text)) {
      lengths.push_back(text.size());
    } else {
      for (std::size_t c = a; c < b; ++c) lengths.push_back(cps[c].length);
    }
  }
  return lengths;
}

}  // namespace

std::vector<std::size_t> segment_han(std::string_view run) {
  const auto& dict = mandarin_dictionary();
  auto cps = utf8::decode(run);
  const std::size_t n = cps.size();
  const std::size_t longest = std::min<std::size_t>(dict.max_word_chars(), 16);
  auto byte_at = [&](std::size_t i) { return i < n ? cps[i].offset : run.size(); };
  // best[i]: log probability of the best segmentation of characters i..n; next[i]: its first cut.
  std::vector<double> best(n + 1, 0.0);
  std::vector<std::size_t> next(n + 1, n);
  for (std::size_t i = n; i-- > 0;) {
    best[i] = -std::numeric_limits<double>::infinity();
    for (std::size_t j = i + 1; j <= std::min(n, i + longest); ++j) {
      auto piece = run.substr(byte_at(i), byte_at(j) - byte_at(i));
      auto p = dict.log_probability(piece);
      if (!p && j != i + 1) continue;
      double score = p.value_or(dict.unknown_log_probability()) + best[j];
      if (score > best[i]) {
        best[i] = score;
        next[i] = j;
      }
    }
  }
  std::vector<std::size_t> lengths;
  for (std::size_t i = 0; i < n; i = next[i]) {
    auto word = run.substr(byte_at(i), byte_at(next[i]) - byte_at(i));
    auto p = dict.log_probability(word);
    if (next[i] - i >= 2 && p && dict.rare(*p) && !own_vocabulary().contains(word)) {
      for (auto length : resplit(word)) lengths.push_back(length);
    } else {
      lengths.push_back(word.size());
    }
  }
  return lengths;
}

TokenStream scan(std::string_view text) {
  TokenStream out;
  auto tokens = tokenize(text);
  std::size_t previous_end = 0;
  for (std::size_t i = 0; i < tokens.size();) {
    const auto& token = tokens[i];
    // A blank line between tokens ends a paragraph.
    auto gap = text.substr(previous_end, token.begin - previous_end);
    if (auto first = gap.find('\n'); first != std::string_view::npos &&
                                      gap.find('\n', first + 1) != std::string_view::npos)
      out.marks.push_back({'\n', previous_end, token.begin, out.words.size(), true});
    if (token.kind == TokenKind::punctuation) {
      auto cp = utf8::decode(token.text).front().value;
      out.marks.push_back({fold_mark(cp), token.begin, token.end, out.words.size(), false});
      previous_end = token.end;
      ++i;
      continue;
    }
    bool han = utf8::is_cjk(utf8::decode(token.text).front().value);
    if (!han) {
      out.words.push_back(make_word(text, token.begin, token.end, false));
      previous_end = token.end;
      ++i;
      continue;
    }
    // A run of adjacent Han characters (no space or punctuation between them).
    std::size_t j = i + 1;
    while (j < tokens.size() && tokens[j].begin == tokens[j - 1].end &&
           tokens[j].kind != TokenKind::punctuation &&
           utf8::is_cjk(utf8::decode(tokens[j].text).front().value))
      ++j;
    std::size_t begin = token.begin;
    auto run = text.substr(begin, tokens[j - 1].end - begin);
    for (auto length : segment_han(run)) {
      out.words.push_back(make_word(text, begin, begin + length, true));
      begin += length;
    }
    previous_end = tokens[j - 1].end;
    i = j;
  }
  return out;
}

}  // namespace orate::text::detail
