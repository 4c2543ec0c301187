// The intention tagger, in the manner of VADER (Hutto & Gilbert 2014): word evidence from an
// emotion lexicon and (English) VADER valences, boosted by intensifiers in the three words
// before, damped by "kind of", flipped by negation, shifted by "but", raised by ALL CAPS and
// exclamation marks; decided per phrase and per sentence.
#include <algorithm>
#include <array>
#include <cmath>
#include <span>

#include "lookup.hpp"
#include "orate/text/lexicon.hpp"
#include "stages.hpp"
#include "tables.hpp"

namespace orate::text::detail {

namespace {

using T = IntentionTag;
constexpr std::size_t kEmotions = 6;  // happiness..disgust; emphasis is decided apart

// VADER's constants.
constexpr double kCapsBoost = 0.733;
constexpr double kNegationScalar = -0.74;
constexpr double kExclamationBoost = 0.292;
constexpr double kBeforeContrast = 0.5, kAfterContrast = 1.5;
// This tagger's decision thresholds (fitted on tests/text/data, see docs/text.md).
constexpr double kMinEmotion = 0.5;       // emotion evidence for a tag
constexpr double kMinCompound = 0.55;     // VADER compound for happiness without emotion words
constexpr double kMinEmphasis = 1.0;      // emphasis evidence for an emphasis tag

struct Evidence {
  std::array<double, kEmotions> emotion{};
  double valence = 0.0;     // VADER scale, summed
  double emphasis = 0.0;
  bool any_lexical = false;
  void add(const Evidence& other) {
    for (std::size_t k = 0; k < kEmotions; ++k) emotion[k] += other.emotion[k];
    valence += other.valence;
    emphasis += other.emphasis;
    any_lexical |= other.any_lexical;
  }
};

const PhraseIndex<EmotionEntry>& emotion_index(bool han) {
  static const PhraseIndex<EmotionEntry> english(english_emotion_entries(), false);
  static const PhraseIndex<EmotionEntry> mandarin(mandarin_emotion_entries(), true);
  return han ? mandarin : english;
}

bool contains(std::span<const std::string_view> list, std::string_view word) {
  return std::find(list.begin(), list.end(), word) != list.end();
}

// The booster scalar of words just before word i ("very happy", "kind of sad"), with VADER's
// decay by distance.
double boost_before(const TextAnalysis& analysis, std::size_t i) {
  const auto& words = analysis.words;
  double total = 0.0;
  static constexpr double decay[] = {1.0, 0.95, 0.9};
  for (std::size_t d = 1; d <= 3 && d <= i; ++d) {
    const auto& w = words[i - d];
    if (w.phrase != words[i].phrase) break;
    auto boosters = w.han ? mandarin_boosters() : english_boosters();
    for (const auto& b : boosters) {
      bool hit = b.key == w.folded;
      // two-word dampers: "kind of", "a bit"
      if (!hit && d + 1 <= i && b.key.find(' ') != std::string_view::npos)
        hit = b.key == words[i - d - 1].folded + " " + w.folded;
      if (hit) {
        total += b.scalar * decay[d - 1];
        break;
      }
    }
  }
  return total;
}

struct Decision {
  std::optional<T> tag;
  double intensity = 0.0;
};

double squash(double x, double alpha) { return x / std::sqrt(x * x + alpha); }

Decision decide(const Evidence& e) {
  std::size_t best = 0;
  for (std::size_t k = 1; k < kEmotions; ++k)
    if (e.emotion[k] > e.emotion[best]) best = k;
  double emphasis = std::min(e.emphasis, 4.0);
  if (e.emotion[best] >= kMinEmotion) {
    double s = e.emotion[best] + 0.15 * emphasis;
    return {static_cast<T>(best), std::clamp(squash(s, 1.0), 0.0, 1.0)};
  }
  double compound = squash(e.valence, 15.0);  // VADER's normalisation
  if (compound >= kMinCompound) return {T::happiness, compound};
  if (emphasis >= kMinEmphasis) return {T::emphasis, std::clamp(squash(emphasis, 2.0), 0.0, 1.0)};
  return {};
}

// Greetings and farewells are politeness, not emotion ("good morning", "nice to meet you").
bool greets(SemanticKind kind) {
  return kind == SemanticKind::greeting || kind == SemanticKind::farewell;
}

}  // namespace

void tag_intentions(const Markup& markup, TextAnalysis& analysis) {
  const auto& words = analysis.words;
  if (words.empty()) return;
  auto negated = negation_scope(analysis);
  // polite: no evidence at all; thanking: the emotion lexicon's mild warmth, no VADER valence.
  std::vector<bool> polite(words.size(), false), thanking(words.size(), false);
  std::vector<bool> emphasised(words.size(), false);
  for (const auto& tag : analysis.semantic) {
    for (std::size_t w = tag.first_word; w < tag.first_word + tag.word_count; ++w) {
      if (greets(tag.kind)) polite[w] = true;
      // Thanks and answers ("yes, I agree") carry no valence either.
      if (tag.kind == SemanticKind::thanks || tag.kind == SemanticKind::yes ||
          tag.kind == SemanticKind::no)
        thanking[w] = true;
      if (tag.kind == SemanticKind::emphasis && tag.forced) emphasised[w] = true;
    }
  }
  // Words that ask for emphasis on their own ("千万别忘了", "you must never").
  static constexpr std::string_view strong_emphasis[] = {"千万", "务必", "must", "crucial"};
  const ValenceLexicon* vader = nullptr;
  for (const auto& w : words)
    if (!w.han) vader = &vader_lexicon();

  std::vector<Evidence> phrase_evidence(analysis.phrases.size());
  for (std::size_t s = 0; s < analysis.sentences.size(); ++s) {
    const auto& sentence = analysis.sentences[s];
    const std::size_t first = sentence.first_word, stop = first + sentence.word_count;
    bool shouting = true;
    for (std::size_t w = first; w < stop; ++w)
      shouting &= words[w].han || words[w].all_caps || words[w].folded.size() < 2;
    // "but": what comes before it counts half, what follows one and a half.
    std::size_t contrast = stop;
    for (std::size_t w = first + 1; w < stop; ++w) {
      auto list = words[w].han ? mandarin_contrasts() : english_contrasts();
      if (contains(list, words[w].folded)) contrast = w;
    }
    for (std::size_t i = first; i < stop;) {
      const auto& word = words[i];
      const auto& phrase = analysis.phrases[word.phrase];
      Evidence e;
      double factor = contrast == stop ? 1.0 : i < contrast ? kBeforeContrast : kAfterContrast;
      auto candidates = emotion_index(word.han).matches(words, i, phrase.first_word + phrase.word_count);
      bool negated_here = negated[i];
      const EmotionEntry* entry = candidates.empty() ? nullptr : candidates.front().first;
      std::size_t n = candidates.empty() ? 1 : candidates.front().second;
      if (!entry) {
        if (auto rest = han_negated_rest(word); !rest.empty()) {
          entry = emotion_index(true).find(rest);
          negated_here = entry != nullptr;
        }
      }
      double boost = boost_before(analysis, i);
      bool caps = word.all_caps && !shouting;
      if (entry && !polite[i]) {
        double weight = entry->weight * (1.0 + boost);
        if (caps) weight += kCapsBoost * entry->weight;
        if (negated_here) {
          // "not happy" reads as a little sad; "not afraid", "not angry" as nothing in particular.
          if (entry->tag == T::happiness) e.emotion[static_cast<std::size_t>(T::sadness)] += 0.5 * weight;
        } else {
          e.emotion[static_cast<std::size_t>(entry->tag)] += weight;
        }
        e.any_lexical = true;
      }
      // Valence: VADER for English, the category's sign for Mandarin.
      if (!polite[i] && !thanking[i]) {
        double valence = 0.0;
        if (!word.han && vader) {
          std::string key;
          for (std::size_t k = i; k < i + n; ++k) key += (k > i ? " " : "") + words[k].folded;
          valence = vader->valence(key).value_or(vader->valence(word.folded).value_or(0.0));
        } else if (entry && entry->tag != T::surprise) {
          valence = (entry->tag == T::happiness ? 2.0 : -2.0) * entry->weight;
        }
        if (valence != 0.0) {
          valence += (valence > 0 ? 1.0 : -1.0) * boost * std::abs(valence) / 2.0;
          if (caps) valence += valence > 0 ? kCapsBoost : -kCapsBoost;
          if (negated_here) valence *= kNegationScalar;
          e.valence += valence;
        }
      }
      // Emphasis: intensifiers and emphasis words, capitals, markup.
      auto emphasis_words = word.han ? mandarin_emphasis_words() : english_emphasis_words();
      if (contains(emphasis_words, word.folded) && !negated[i])
        e.emphasis += contains(strong_emphasis, word.folded) ? 1.0 : 0.6;
      if (caps) e.emphasis += 1.0;
      if (emphasised[i]) e.emphasis += 2.0;
      for (auto& v : e.emotion) v *= factor;
      e.valence *= factor;
      phrase_evidence[word.phrase].add(e);
      i += n;
    }
  }

  // Punctuation: ! raises whatever the phrase carries; ?! is surprise.
  for (std::size_t p = 0; p < analysis.phrases.size(); ++p) {
    const auto& phrase = analysis.phrases[p];
    auto tail_begin = words[phrase.first_word + phrase.word_count - 1].end;
    auto tail = std::string_view(analysis.text).substr(tail_begin, phrase.end - tail_begin);
    int bangs = 0;
    bool question = false;
    for (std::size_t k = 0; k < tail.size(); ++k) {
      if (tail[k] == '!') ++bangs;
      if (tail[k] == '?') question = true;
      if (tail.substr(k).starts_with("！")) ++bangs;
      if (tail.substr(k).starts_with("？")) question = true;
    }
    bangs = std::min(bangs, 4);
    auto& e = phrase_evidence[p];
    if (bangs && question) e.emotion[static_cast<std::size_t>(T::surprise)] += 0.6;
    for (auto& v : e.emotion)
      if (v > 0) v += kExclamationBoost * bangs;
    if (e.valence != 0) e.valence += (e.valence > 0 ? 1 : -1) * kExclamationBoost * bangs;
    e.emphasis += 0.5 * bangs;
  }

  for (std::size_t s = 0; s < analysis.sentences.size(); ++s) {
    auto& sentence = analysis.sentences[s];
    Evidence total;
    for (std::size_t p = sentence.first_phrase; p < sentence.first_phrase + sentence.phrase_count; ++p)
      total.add(phrase_evidence[p]);
    auto decision = decide(total);
    sentence.intention = decision.tag;
    sentence.intensity = decision.intensity;
    for (std::size_t p = sentence.first_phrase; p < sentence.first_phrase + sentence.phrase_count; ++p) {
      auto own = decide(phrase_evidence[p]);
      auto& phrase = analysis.phrases[p];
      if (!own.tag) own = decision;  // a phrase with no evidence of its own: its sentence's
      phrase.intention = own.tag;
      phrase.intensity = own.intensity;
    }
  }

  // Markup emotions replace what the lexicons found, from the tag to [/emotion] or the end of
  // its sentence.
  std::vector<std::size_t> scope_end;
  for (const auto& emotion : markup.emotions) {
    std::size_t end = emotion.end;
    if (end == std::string_view::npos) {
      end = analysis.text.size();
      for (const auto& sentence : analysis.sentences)
        if (sentence.end > emotion.begin) {
          end = sentence.end;
          break;
        }
    }
    scope_end.push_back(end);
  }
  std::vector<IntentionSpan> forced;
  for (std::size_t m = 0; m < markup.emotions.size(); ++m) {
    const auto& emotion = markup.emotions[m];
    const std::size_t end = scope_end[m];
    for (std::size_t s = 0; s < analysis.sentences.size(); ++s) {
      auto& sentence = analysis.sentences[s];
      if (sentence.end <= emotion.begin || sentence.begin >= end) continue;
      sentence.intention = emotion.tag;
      sentence.intensity = emotion.tag ? emotion.intensity : 0.0;
      for (std::size_t p = sentence.first_phrase; p < sentence.first_phrase + sentence.phrase_count; ++p) {
        auto& phrase = analysis.phrases[p];
        if (phrase.end <= emotion.begin || phrase.begin >= end) continue;
        phrase.intention = emotion.tag;
        phrase.intensity = sentence.intensity;
      }
    }
    if (!emotion.tag) continue;
    // The span: the words inside it.
    std::size_t begin_byte = end, end_byte = emotion.begin, sentence_index = 0;
    for (const auto& w : words) {
      if (w.begin >= emotion.begin && w.end <= end) {
        if (begin_byte == end) sentence_index = analysis.phrases[w.phrase].sentence;
        begin_byte = std::min(begin_byte, w.begin);
        end_byte = std::max(end_byte, w.end);
      }
    }
    if (begin_byte < end_byte)
      forced.push_back({*emotion.tag, emotion.intensity, begin_byte, end_byte, sentence_index, true});
  }

  // Spans: runs of phrases of one sentence with the same tag, except where markup decided.
  std::vector<IntentionSpan> spans;
  auto overlaps_forced = [&](std::size_t b, std::size_t e) {
    for (std::size_t m = 0; m < markup.emotions.size(); ++m)
      if (b < scope_end[m] && e > markup.emotions[m].begin) return true;
    return false;
  };
  for (const auto& phrase : analysis.phrases) {
    if (!phrase.intention || overlaps_forced(phrase.begin, phrase.end)) continue;
    if (!spans.empty() && !spans.back().forced && spans.back().tag == *phrase.intention &&
        spans.back().sentence == phrase.sentence && spans.back().end <= phrase.begin) {
      spans.back().end = phrase.end;
      spans.back().intensity = std::max(spans.back().intensity, phrase.intensity);
      continue;
    }
    spans.push_back({*phrase.intention, phrase.intensity, phrase.begin, phrase.end, phrase.sentence, false});
  }
  spans.insert(spans.end(), forced.begin(), forced.end());
  std::stable_sort(spans.begin(), spans.end(),
                   [](const IntentionSpan& a, const IntentionSpan& b) { return a.begin < b.begin; });
  analysis.intentions = std::move(spans);
}

}  // namespace orate::text::detail
