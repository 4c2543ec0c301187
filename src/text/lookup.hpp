// Private: longest-match lookup of lexicon keys over consecutive words of one phrase.
#pragma once

#include <algorithm>
#include <span>
#include <string>
#include <unordered_map>
#include <utility>
#include <vector>

#include "orate/core/utf8.hpp"
#include "orate/text/analysis.hpp"

namespace orate::text::detail {

template <typename Entry>
class PhraseIndex {
 public:
  // English keys: words joined by single spaces. Mandarin keys: characters, no spaces.
  PhraseIndex(std::span<const Entry> entries, bool han) : han_(han) {
    for (const auto& entry : entries) {
      map_.emplace(std::string(entry.key), &entry);
      std::size_t size = han ? entry.key.size() : 1 + std::count(entry.key.begin(), entry.key.end(), ' ');
      longest_ = std::max(longest_, size);
    }
  }

  const Entry* find(std::string_view key) const {
    auto it = map_.find(std::string(key));
    return it == map_.end() ? nullptr : it->second;
  }

  // Keys made of words [i, i + n) with every word before `stop` and of this index's script,
  // longest first.
  std::vector<std::pair<const Entry*, std::size_t>> matches(const std::vector<Word>& words,
                                                            std::size_t i, std::size_t stop) const {
    std::vector<std::pair<const Entry*, std::size_t>> out;
    std::string key;
    std::size_t n = 0;
    for (std::size_t j = i; j < stop && words[j].han == han_; ++j) {
      if (!han_ && j > i) key += ' ';
      key += words[j].folded;
      ++n;
      if (han_ ? key.size() > longest_ : n > longest_) break;
      if (auto* entry = find(key)) out.emplace_back(entry, n);
    }
    std::reverse(out.begin(), out.end());
    // English contractions: "I'm" -> "i", "you're" -> "you".
    if (!han_ && out.empty() && i < stop && !words[i].han) {
      const auto& first = words[i].folded;
      auto apostrophe = first.find('\'');
      if (apostrophe != std::string::npos && apostrophe > 0) {
        if (auto* entry = find(first.substr(0, apostrophe))) out.emplace_back(entry, 1);
      }
    }
    return out;
  }

 private:
  std::unordered_map<std::string, const Entry*> map_;
  std::size_t longest_ = 1;  // words (English) or bytes (Mandarin)
  bool han_;
};

// 不大 -> 大, 没意思 -> 意思: the rest of a Mandarin word after a negating first character.
inline std::string_view han_negated_rest(const Word& word) {
  if (!word.han) return {};
  auto cps = utf8::decode(word.folded);
  if (cps.size() < 2) return {};
  char32_t first = cps[0].value;
  if (first != U'不' && first != U'没' && first != U'别' && first != U'未') return {};
  return std::string_view(word.folded).substr(cps[1].offset);
}

}  // namespace orate::text::detail
