// Private: the token stream the analysis works on (words with Mandarin segmented, punctuation).
#pragma once

#include <string>
#include <string_view>
#include <vector>

#include "orate/text/analysis.hpp"

namespace orate::text::detail {

struct Mark {
  char32_t cp = 0;           // the punctuation character (full-width folded to ASCII)
  std::size_t begin = 0, end = 0;
  std::size_t before_word = 0;  // index of the next word
  bool paragraph = false;    // a blank line (cp is '\n')
};

struct TokenStream {
  std::vector<Word> words;
  std::vector<Mark> marks;
};

// Words of the text: tokenize()'s Latin words and numbers, and runs of Han characters cut into
// dictionary words (maximum-probability path over the word lattice, as jieba does without its
// HMM; characters not in the dictionary stay single).
TokenStream scan(std::string_view text);

// The segmentation of one run of Han characters: byte lengths of the words.
std::vector<std::size_t> segment_han(std::string_view run);

}  // namespace orate::text::detail
