// The semantic tagger: lexicon entries (longest match first), context rules for ambiguous words,
// numbers by value, negation, then markup. A word carries at most one tag.
#include <algorithm>
#include <unordered_set>

#include "lookup.hpp"
#include "orate/core/error.hpp"
#include "orate/core/utf8.hpp"
#include "orate/text/normalize.hpp"
#include "stages.hpp"
#include "tables.hpp"

namespace orate::text::detail {

namespace {

using K = SemanticKind;
using Set = std::unordered_set<std::string_view>;

const PhraseIndex<SemanticEntry>& english_index() {
  static const PhraseIndex<SemanticEntry> index(english_semantic_entries(), false);
  return index;
}
const PhraseIndex<SemanticEntry>& mandarin_index() {
  static const PhraseIndex<SemanticEntry> index(mandarin_semantic_entries(), true);
  return index;
}

// Context of word i inside its sentence.
struct Context {
  const TextAnalysis& analysis;
  const Sentence& sentence;
  const Phrase& phrase;
  std::size_t i;
  std::size_t n;  // words in the matched key

  std::string_view word(std::ptrdiff_t offset) const {
    auto j = static_cast<std::ptrdiff_t>(i) + offset;
    if (offset > 0) j += static_cast<std::ptrdiff_t>(n) - 1;
    auto first = static_cast<std::ptrdiff_t>(sentence.first_word);
    auto last = first + static_cast<std::ptrdiff_t>(sentence.word_count);
    if (j < first || j >= last) return {};
    return analysis.words[static_cast<std::size_t>(j)].folded;
  }
  std::string_view prev() const { return word(-1); }
  std::string_view next() const { return word(1); }
  bool phrase_start() const { return i == phrase.first_word; }
  std::size_t phrase_words() const { return phrase.word_count; }
};

bool direction(const Context& c, bool left) {
  static const Set exclude_prev_left = {
      "i", "you", "he", "she", "we", "they", "it", "who", "that", "which", "have", "has", "had",
      "having", "nothing", "anything", "something", "everything", "none", "little", "much", "any",
      "some", "still", "just", "was", "were", "is", "are", "be", "been", "there", "what's", "only",
      "i've", "we've", "you've", "they've", "she's", "he's", "not", "never", "already", "finally",
      "then", "and"};
  static const Set exclude_next_left = {"over", "behind", "for", "with", "me", "us", "him", "them",
                                        "it", "home", "school", "work", "early", "alone", "out"};
  static const Set exclude_prev_right = {
      "all", "that's", "you're", "is", "are", "was", "were", "be", "it's", "exactly", "quite",
      "not", "i'm", "we're", "they're", "he's", "she's", "absolutely", "so", "am", "civil",
      "human", "equal", "legal", "do", "did", "get", "got", "done", "just", "totally"};
  static const Set exclude_next_right = {
      "now", "away", "here", "there", "then", "thing", "things", "answer", "way", "time",
      "choice", "decision", "person", "people", "moment", "to", "after", "before", "back", "into",
      "in", "on", "at", "behind", "next", "track", "one", "words", "idea", "place", "off"};
  static const Set include_prev = {
      "to", "the", "on", "your", "my", "his", "her", "their", "our", "its", "turn", "turns",
      "turned", "turning", "go", "goes", "went", "going", "move", "moving", "moved", "look",
      "looking", "looked", "keep", "far", "upper", "lower", "top", "bottom", "bear", "veer",
      "swipe", "step", "slightly", "hard", "toward", "towards", "from", "at", "sharp", "face",
      "facing", "lean", "point", "pointing", "or", "and", "steer", "slide", "head"};
  static const Set side_next = {
      "side", "hand", "hands", "arm", "arms", "leg", "legs", "foot", "feet", "eye", "ear",
      "corner", "turn", "turns", "lane", "wing", "of", "edge", "column", "panel", "shoulder",
      "field", "bank", "half", "window", "door", "page", "screen", "margin", "knee", "wrist",
      "and", "or"};
  auto prev = c.prev(), next = c.next();
  if (left ? exclude_prev_left.contains(prev) || exclude_next_left.contains(next)
           : exclude_prev_right.contains(prev) || exclude_next_right.contains(next))
    return false;
  if (include_prev.contains(prev) || side_next.contains(next)) return true;
  return c.phrase_start() && (left || c.phrase_words() > 1);
}

bool rule_holds(Rule rule, const Context& c) {
  static const Set completive = {
      "give", "gave", "given", "giving", "gives", "set", "sets", "setting", "make", "made",
      "makes", "making", "end", "ended", "ends", "ending", "show", "showed", "shows", "showing",
      "shut", "break", "broke", "mix", "mixed", "fill", "filled", "wrap", "wrapped", "sum",
      "catch", "caught", "pick", "picked", "picks", "hang", "hung", "clean", "cleaned", "use",
      "used", "speak", "spoke", "hurry", "cheer", "back", "backed", "sign", "signed", "come",
      "came", "coming", "bring", "brought", "put", "tidy", "eat", "ate", "line", "lined",
      "follow", "followed", "split", "blow", "blew", "beat", "dress", "warm", "warmed", "keep",
      "kept", "what's", "whats", "fed", "add", "added", "open", "opened", "turn", "turned",
      "shows", "mess", "messed", "screw", "screwed", "grow", "grew", "grown", "wake", "woke",
      "sum", "call", "called", "pay", "paid", "free", "freed", "hook", "hooked"};
  static const Set completive_down = {
      "break", "broke", "broken", "breaking", "shut", "shutting", "let", "letting", "turn",
      "turned", "turning", "narrow", "track", "tracked", "hand", "handed", "write", "wrote",
      "written", "writing", "note", "noted", "jot", "pin", "nail", "water", "tone", "toned",
      "play", "played", "count", "counting", "burn", "burned", "burnt", "close", "closed"};
  static const Set possessive = {"my", "your", "his", "her", "our", "their", "its"};
  static const Set pronoun_one = {
      "this", "that", "the", "which", "each", "every", "no", "any", "some", "another", "little",
      "only", "last", "other", "right", "wrong", "next", "same", "new", "old", "good", "bad",
      "big", "small", "special", "lucky", "red", "blue", "green", "black", "white", "such", "a",
      "someone", "anyone"};
  static const Set time_second = {"a", "one", "per", "few", "every", "each", "split", "half",
                                  "nano", "this"};
  static const Set after_second = {"ago", "later", "long", "left", "apart", "now", "please"};
  static const Set auxiliaries = {
      "is", "are", "was", "were", "do", "does", "did", "can", "could", "will", "would",
      "should", "shall", "may", "might", "have", "has", "had", "am", "must", "much", "many",
      "long", "far", "often", "old", "about", "if", "else", "kind", "time", "happened"};
  static const Set intensified = {
      "much", "many", "far", "long", "fast", "quickly", "hard", "often", "busy", "tired",
      "hungry", "important", "beautiful", "good", "bad", "happy", "sad", "big", "small", "huge",
      "tiny", "great", "cool", "hot", "cold", "excited", "proud", "sorry", "glad", "angry",
      "afraid", "scared", "cute", "funny", "easy", "difficult", "hard", "late", "early", "close",
      "kind", "nice", "lovely", "beautiful", "delicious", "boring", "loud", "quiet", "strong",
      "high", "low", "well", "badly", "amazing", "wonderful", "terrible", "awful", "lucky",
      "grateful", "thankful", "disgusting", "surprised"};
  switch (rule) {
    case Rule::always: return true;
    case Rule::direction: return direction(c, c.analysis.words[c.i].folded == "left");
    case Rule::up:
      return !completive.contains(c.prev()) && c.next() != "to" && c.next() != "until";
    case Rule::down: return !completive_down.contains(c.prev()) && c.next() != "payment";
    case Rule::back:
      return !possessive.contains(c.prev()) && c.next() != "then" && c.next() != "up" &&
             c.prev() != "lower" && c.prev() != "upper";
    case Rule::one: {
      auto ordinal = c.prev().empty() ? std::nullopt : number_value(c.prev());  // "the third one"
      return !pronoun_one.contains(c.prev()) && c.next() != "another" && !(ordinal && ordinal->ordinal);
    }
    case Rule::second: {
      auto prev = c.prev();
      if (time_second.contains(prev) || after_second.contains(c.next())) return false;
      return prev.empty() || !number_value(prev);
    }
    case Rule::standalone: return c.phrase_words() <= c.n + 1 && c.i <= c.phrase.first_word + 1;
    case Rule::phrase_initial: {
      static const Set openers = {"please", "just", "now", "oh", "hey", "so", "ok", "okay",
                                  "and", "but", "i'll", "we'll", "请", "先"};
      return c.phrase_start() || openers.contains(c.prev());
    }
    case Rule::wh_question:
      if (c.sentence.question) return true;
      return c.i == c.sentence.first_word && auxiliaries.contains(c.next());
    case Rule::question_particle:
      return c.i + 1 == c.sentence.first_word + c.sentence.word_count;
    case Rule::intensifier: {
      auto next = c.next();
      if (next == "a" || next == "an") next = c.word(2);
      static const PhraseIndex<EmotionEntry> emotions(english_emotion_entries(), false);
      return intensified.contains(next) || emotions.find(next) != nullptr;
    }
  }
  return false;
}

// Mandarin numerals with a classifier or ordinal prefix: 三个, 两位, 第五. Value or nullopt.
std::optional<long long> han_numeral(const Word& word, const TextAnalysis& analysis, std::size_t i) {
  static const std::u32string_view classifiers =
      U"个位次件条天年种本只张名家遍步层号岁块份句项组颗棵辆台杯瓶双部首门支节间座把周月点";
  auto cps = utf8::decode(word.folded);
  std::string_view body = word.folded;
  if (cps.size() > 1 && classifiers.find(cps.back().value) != std::u32string_view::npos)
    body = body.substr(0, cps.back().offset);
  auto value = number_value(body);
  if (!value) return std::nullopt;
  // 一个, 一位 is the indefinite article ("a"), unless it counts: 只有一个, 就一次.
  if (value->value == 1 && !value->ordinal && body.size() < word.folded.size()) {
    static const std::string_view counting[] = {"只", "仅", "就", "唯", "只有", "仅有", "就是"};
    bool counts = false;
    for (auto c : counting) counts |= i > 0 && analysis.words[i - 1].folded == c;
    if (!counts) return std::nullopt;
  }
  if (body == "一" && cps.size() == 1) {
    // 看一看 (reduplication), 一 before 下/些/样 (not a count)
    const auto& words = analysis.words;
    if (i > 0 && i + 1 < words.size() && words[i - 1].folded == words[i + 1].folded) return std::nullopt;
    if (i + 1 < words.size()) {
      auto next = utf8::decode(words[i + 1].folded).front().value;
      if (std::u32string_view(U"下些样起直定般切会边").find(next) != std::u32string_view::npos)
        return std::nullopt;
    }
  }
  return value->value;
}

std::optional<K> number_kind(long long value) {
  if (value < 1 || value > 5) return std::nullopt;
  static constexpr K kinds[] = {K::one, K::two, K::three, K::four, K::five};
  return kinds[value - 1];
}

SemanticTag make_tag(const TextAnalysis& analysis, K kind, std::size_t head, std::size_t first,
                     std::size_t count, bool forced) {
  SemanticTag tag;
  tag.kind = kind;
  tag.word = head;
  tag.first_word = first;
  tag.word_count = count;
  tag.begin = analysis.words[first].begin;
  tag.end = analysis.words[first + count - 1].end;
  tag.text = analysis.text.substr(tag.begin, tag.end - tag.begin);
  tag.forced = forced;
  return tag;
}

std::size_t first_word_at(const TextAnalysis& analysis, std::size_t at) {
  auto it = std::lower_bound(analysis.words.begin(), analysis.words.end(), at,
                             [](const Word& w, std::size_t offset) { return w.begin < offset; });
  return static_cast<std::size_t>(it - analysis.words.begin());
}

}  // namespace

bool is_negator(const Word& word) {
  auto list = word.han ? mandarin_negators() : english_negators();
  if (std::find(list.begin(), list.end(), word.folded) != list.end()) return true;
  return !word.han && word.folded.ends_with("n't");
}

std::vector<bool> negation_scope(const TextAnalysis& analysis) {
  const auto& words = analysis.words;
  std::vector<bool> negated(words.size(), false);
  for (std::size_t i = 0; i < words.size(); ++i) {
    if (!is_negator(words[i])) continue;
    // "not only ... but", "no doubt": no negation of what follows.
    if (i + 1 < words.size() && (words[i + 1].folded == "only" || words[i + 1].folded == "doubt" ||
                                 words[i + 1].folded == "just"))
      continue;
    std::size_t reach = words[i].han ? 2 : 3;
    for (std::size_t j = i + 1; j < words.size() && j <= i + reach; ++j) {
      if (words[j].phrase != words[i].phrase) break;
      auto contrasts = words[j].han ? mandarin_contrasts() : english_contrasts();
      if (std::find(contrasts.begin(), contrasts.end(), words[j].folded) != contrasts.end()) break;
      negated[j] = true;
    }
  }
  return negated;
}

void tag_semantics(const Markup& markup, TextAnalysis& analysis) {
  const auto& words = analysis.words;
  std::vector<bool> taken(words.size(), false);
  std::vector<SemanticTag> tags;

  // Markup first: it wins over the lexicons.
  for (const auto& gesture : markup.gestures) {
    std::size_t w = first_word_at(analysis, gesture.at);
    if (w >= words.size())
      fail("{}: '[gesture:{}]' at byte {} has no word after it", markup.what,
           gesture.kind == K::clip ? gesture.clip : std::string(to_string(gesture.kind)),
           gesture.source);
    if (taken[w]) continue;  // two gestures on one word: the first wins
    auto tag = make_tag(analysis, gesture.kind, w, w, 1, true);
    tag.clip = gesture.clip;
    tags.push_back(std::move(tag));
    taken[w] = true;
  }
  for (const auto& emphasis : markup.emphases) {
    std::size_t first = first_word_at(analysis, emphasis.begin);
    std::size_t last = first_word_at(analysis, emphasis.end);
    if (first >= last) continue;  // only punctuation inside
    std::size_t head = first;
    while (head < last && taken[head]) ++head;
    if (head == last) continue;
    tags.push_back(make_tag(analysis, K::emphasis, head, first, last - first, true));
    taken[head] = true;
  }

  auto negated = negation_scope(analysis);
  for (const auto& sentence : analysis.sentences) {
    bool shouting = true;
    for (std::size_t w = sentence.first_word; w < sentence.first_word + sentence.word_count; ++w)
      shouting &= words[w].han || words[w].all_caps || words[w].folded.size() < 2;
    bool question_tagged = false;
    for (std::size_t p = sentence.first_phrase; p < sentence.first_phrase + sentence.phrase_count; ++p) {
      const auto& phrase = analysis.phrases[p];
      const std::size_t stop = phrase.first_word + phrase.word_count;
      for (std::size_t i = phrase.first_word; i < stop;) {
        if (taken[i]) {
          ++i;
          continue;
        }
        const auto& word = words[i];
        const auto& index = word.han ? mandarin_index() : english_index();
        auto candidates = index.matches(words, i, stop);
        bool negated_here = false;
        if (candidates.empty()) {
          if (auto rest = han_negated_rest(word); !rest.empty()) {
            if (auto* entry = index.find(rest)) candidates.emplace_back(entry, 1);
            negated_here = true;
          }
        }
        bool matched = false;  // an entry applied (or a fixed expression blocked the words)
        std::size_t advance = 1;
        for (auto [entry, n] : candidates) {
          if (entry->block) {
            matched = true;
            advance = n;
            break;
          }
          Context context{analysis, sentence, phrase, i, n};
          std::size_t head = i + std::min<std::size_t>(entry->head, n - 1);
          bool span_free = true;
          for (std::size_t k = i; k < i + n; ++k) span_free &= !taken[k];
          if (!span_free || !rule_holds(entry->rule, context) ||
              (entry->kind == K::question && question_tagged))
            continue;
          matched = true;
          advance = n;
          bool cancelled = negation_cancels(entry->kind) && (negated[head] || negated_here);
          if (!cancelled) {
            tags.push_back(make_tag(analysis, entry->kind, head, i, n, false));
            taken[head] = true;
            question_tagged |= entry->kind == K::question;
          }
          break;
        }
        if (matched) {
          i += advance;
          continue;
        }
        const bool entry = !candidates.empty();  // a word whose entries' rules all failed
        // "absolutely" is a yes alone ("Absolutely!"), emphasis inside a phrase.
        if (entry && !word.han && !negated[i]) {
          auto emphasis = english_emphasis_words();
          if (std::find(emphasis.begin(), emphasis.end(), word.folded) != emphasis.end()) {
            tags.push_back(make_tag(analysis, K::emphasis, i, i, 1, false));
            taken[i] = true;
            ++i;
            continue;
          }
        }
        // Numbers by value: 3, third, 3rd, 三, 两个, 第五.
        std::optional<K> kind;
        if (!entry && word.number) kind = number_kind(*word.number);
        if (!entry && word.han && !kind)
          if (auto value = han_numeral(word, analysis, i)) kind = number_kind(*value);
        if (!kind && !entry && word.all_caps && !shouting) kind = K::emphasis;
        if (kind) {
          tags.push_back(make_tag(analysis, *kind, i, i, 1, false));
          taken[i] = true;
        }
        ++i;
      }
    }
    // A question without a question word: the gesture goes on its last word (the rise), else
    // its first.
    if (sentence.question && !question_tagged && sentence.word_count > 0) {
      std::size_t last = sentence.first_word + sentence.word_count - 1;
      std::size_t w = !taken[last] ? last : sentence.first_word;
      if (!taken[w]) {
        tags.push_back(make_tag(analysis, K::question, w, w, 1, false));
        taken[w] = true;
      }
    }
  }
  std::stable_sort(tags.begin(), tags.end(),
                   [](const SemanticTag& a, const SemanticTag& b) { return a.begin < b.begin; });
  analysis.semantic = std::move(tags);
}

}  // namespace orate::text::detail
