// Cutting an utterance into pieces; see phrases.hpp.
#include "orate/server/phrases.hpp"

#include <algorithm>
#include <cmath>
#include <cstddef>
#include <optional>

namespace orate::server {
namespace {

bool is_space(char c) { return c == ' ' || c == '\t' || c == '\n' || c == '\r'; }

// A byte of a word: ASCII letters and digits, and every byte of a multi-byte UTF-8 character
// except the full-width punctuation handled below.
bool is_word_byte(unsigned char c) {
  return (c >= '0' && c <= '9') || (c >= 'a' && c <= 'z') || (c >= 'A' && c <= 'Z') || c >= 0x80;
}

// Full-width sentence ends and clause marks (3-byte UTF-8) at `i`, or 0.
enum class Mark { none, sentence, clause };
Mark full_width_mark(std::string_view text, std::size_t i) {
  if (i + 3 > text.size()) return Mark::none;
  const std::string_view s = text.substr(i, 3);
  if (s == "\xE3\x80\x82" || s == "\xEF\xBC\x81" || s == "\xEF\xBC\x9F") return Mark::sentence;
  if (s == "\xEF\xBC\x8C" || s == "\xEF\xBC\x9B" || s == "\xEF\xBC\x9A" || s == "\xE3\x80\x81")
    return Mark::clause;
  return Mark::none;
}

// One scanned position where a piece may end: the byte after the mark (and its closing quotes),
// the number of words before it, and whether it ends a sentence.
struct Boundary {
  std::size_t end = 0;
  int words_before = 0;
  bool sentence = false;
  std::string open_emotion;  // an [emotion:..] open here that a later [/emotion] closes
};

struct Scan {
  std::vector<Boundary> boundaries;
  int words = 0;
};

Scan scan(std::string_view text, bool markup) {
  Scan out;
  bool in_word = false;
  bool star = false;          // inside *..*
  int emphasis_elements = 0;  // inside <emphasis>..</emphasis>
  std::string emotion;        // the last [emotion:..] not yet closed
  auto closed_later = [&](std::size_t from) {
    const std::size_t close = text.find("[/emotion]", from);
    const std::size_t reopen = text.find("[emotion:", from);
    return close != std::string_view::npos && (reopen == std::string_view::npos || close < reopen);
  };
  std::size_t i = 0;
  while (i < text.size()) {
    const char c = text[i];
    if (markup && c == '\\' && i + 1 < text.size()) {  // an escaped character is text
      in_word = false;
      i += 2;
      continue;
    }
    if (markup && c == '[') {
      const std::size_t close = text.find(']', i);
      const std::size_t end = close == std::string_view::npos ? text.size() : close + 1;
      const std::string_view tag = text.substr(i, end - i);
      if (tag.starts_with("[emotion:")) emotion = std::string(tag);
      if (tag == "[/emotion]") emotion.clear();
      in_word = false;
      i = end;
      continue;
    }
    if (markup && c == '<' && i + 1 < text.size() &&
        (text[i + 1] == '/' || is_word_byte(static_cast<unsigned char>(text[i + 1])))) {
      const std::size_t close = text.find('>', i);
      const std::size_t end = close == std::string_view::npos ? text.size() : close + 1;
      const std::string_view tag = text.substr(i, end - i);
      if (tag.starts_with("<emphasis")) ++emphasis_elements;
      if (tag.starts_with("</emphasis")) --emphasis_elements;
      in_word = false;
      i = end;
      continue;
    }
    if (markup && c == '*') {
      const bool word_after =
          i + 1 < text.size() && is_word_byte(static_cast<unsigned char>(text[i + 1]));
      const bool word_before = i > 0 && !is_space(text[i - 1]);
      if (!star && word_after && !in_word) star = true;
      else if (star && word_before) star = false;
      in_word = false;
      ++i;
      continue;
    }
    const bool inside = star || emphasis_elements > 0;
    Mark mark = full_width_mark(text, i);
    std::size_t after = i + (mark == Mark::none ? 1 : 3);
    if (mark == Mark::none && (c == '.' || c == '!' || c == '?' || c == ',' || c == ';' || c == ':')) {
      std::size_t j = i + 1;
      while (j < text.size() && (text[j] == '.' || text[j] == '!' || text[j] == '?')) ++j;
      while (j < text.size() && (text[j] == '"' || text[j] == '\'' || text[j] == ')')) ++j;
      if (j == text.size() || is_space(text[j])) {
        mark = (c == ',' || c == ';' || c == ':') ? Mark::clause : Mark::sentence;
        after = j;
      }
    }
    if (mark != Mark::none) {
      in_word = false;
      if (!inside)
        out.boundaries.push_back({after, out.words, mark == Mark::sentence,
                                  !emotion.empty() && (mark == Mark::clause || closed_later(after))
                                      ? emotion
                                      : ""});
      if (mark == Mark::sentence && !closed_later(after)) emotion.clear();
      i = after;
      continue;
    }
    const bool word = is_word_byte(static_cast<unsigned char>(c));
    if (word && !in_word) ++out.words;
    in_word = word;
    ++i;
  }
  return out;
}

std::string_view trim(std::string_view s) {
  while (!s.empty() && is_space(s.front())) s.remove_prefix(1);
  while (!s.empty() && is_space(s.back())) s.remove_suffix(1);
  return s;
}

}  // namespace

std::vector<std::string> split_utterance(std::string_view text, bool markup,
                                         const SplitOptions& options) {
  const Scan scanned = scan(text, markup);
  // The cuts: every sentence end, and in a long sentence the clause marks chosen greedily (the
  // farthest one keeping the part within max_words, else the nearest one past min_words).
  std::vector<const Boundary*> cuts;
  int piece_start_words = 0;
  const auto& b = scanned.boundaries;
  for (std::size_t k = 0; k < b.size(); ++k) {
    if (b[k].sentence) {
      cuts.push_back(&b[k]);
      piece_start_words = b[k].words_before;
      continue;
    }
    // The sentence's end (in words): the next sentence boundary, or the text's end.
    int sentence_end = scanned.words;
    std::size_t next_clause = b.size();
    for (std::size_t m = k + 1; m < b.size(); ++m) {
      if (next_clause == b.size() && !b[m].sentence) next_clause = m;
      if (b[m].sentence) {
        sentence_end = b[m].words_before;
        break;
      }
    }
    const int words_here = b[k].words_before - piece_start_words;
    const int rest = sentence_end - b[k].words_before;
    if (sentence_end - piece_start_words <= options.max_words || words_here < options.min_words ||
        rest < options.min_words)
      continue;
    const bool next_fits = next_clause < b.size() &&
                           b[next_clause].words_before - piece_start_words <= options.max_words &&
                           sentence_end - b[next_clause].words_before >= options.min_words;
    if (next_fits) continue;  // a later mark still keeps this part short enough
    cuts.push_back(&b[k]);
    piece_start_words = b[k].words_before;
  }

  std::vector<std::string> pieces;
  std::vector<bool> has_words;
  std::size_t begin = 0;
  std::string prefix;
  int words_seen = 0;
  auto add = [&](std::size_t end, int words_before, const std::string& next_prefix) {
    const std::string_view body = trim(text.substr(begin, end - begin));
    const bool words = words_before > words_seen;
    if (!body.empty()) {
      if (!words && !pieces.empty()) {
        pieces.back() += " ";
        pieces.back() += body;
      } else {
        pieces.push_back(prefix + std::string(body));
        has_words.push_back(words);
      }
    }
    words_seen = words_before;
    begin = end;
    prefix = next_prefix;
  };
  for (const Boundary* cut : cuts) add(cut->end, cut->words_before, cut->open_emotion);
  add(text.size(), scanned.words, "");
  // A leading piece without words goes in front of the next one.
  while (pieces.size() > 1 && !has_words.front()) {
    pieces[1] = pieces[0] + " " + pieces[1];
    pieces.erase(pieces.begin());
    has_words.erase(has_words.begin());
  }
  return pieces;
}

std::optional<std::size_t> find_pause_cut(std::span<const float> samples, int sample_rate,
                                          std::size_t from, const PauseCutOptions& options) {
  if (sample_rate <= 0 || from >= samples.size()) return std::nullopt;
  PauseFinder finder(sample_rate, options);
  finder.append(samples.subspan(from));
  const auto cut = finder.find();
  if (!cut) return std::nullopt;
  return from + *cut;
}

PauseFinder::PauseFinder(int sample_rate, const PauseCutOptions& options)
    : window_(sample_rate > 0 ? static_cast<std::size_t>(std::max(1, sample_rate / 50)) : 0),
      sample_rate_(sample_rate),
      options_(options) {}

void PauseFinder::append(std::span<const float> samples) {
  if (window_ == 0) return;
  for (float x : samples) {
    partial_sum_ += double{x} * x;
    if (++partial_count_ < window_) continue;
    rms_.push_back(static_cast<float>(std::sqrt(partial_sum_ / static_cast<double>(window_))));
    partial_sum_ = 0.0;
    partial_count_ = 0;
  }
}

std::optional<std::size_t> PauseFinder::find() const {
  if (rms_.empty()) return std::nullopt;
  std::vector<float> sorted = rms_;
  const auto p90 = sorted.begin() + static_cast<std::ptrdiff_t>(sorted.size() * 9 / 10);
  std::nth_element(sorted.begin(), p90, sorted.end());
  const float threshold = std::max(kSilenceFloor, kSilenceFraction * *p90);
  const double window_seconds = static_cast<double>(window_) / sample_rate_;
  const auto speech_windows =
      static_cast<std::size_t>(std::ceil(options_.min_speech_seconds / window_seconds));
  const auto pause_windows = static_cast<std::size_t>(
      std::max(1.0, std::ceil(options_.min_pause_seconds / window_seconds)));
  std::size_t run = 0;
  for (std::size_t w = 0; w < rms_.size(); ++w) {
    run = rms_[w] < threshold ? run + 1 : 0;
    const std::size_t pause_start = w + 1 - run;
    if (run >= pause_windows && pause_start >= speech_windows)
      return (pause_start + pause_windows / 2) * window_;
  }
  return std::nullopt;
}

void PauseFinder::drop(std::size_t samples) {
  if (window_ == 0) return;
  const std::size_t windows = std::min(rms_.size(), samples / window_);
  rms_.erase(rms_.begin(), rms_.begin() + static_cast<std::ptrdiff_t>(windows));
}

}  // namespace orate::server
