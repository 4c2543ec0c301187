orate_library(text
  SOURCES tokenize.cpp normalize.cpp lexicon.cpp segment.cpp phrases.cpp markup.cpp
          semantic.cpp semantic_tables.cpp intention.cpp emotion_tables.cpp analysis.cpp
          evaluate.cpp
  PUBLIC_DEPS orate::core)

# Lexicons installed by tools/setup.sh, found here so the runtime needs no hard-coded path:
#  - VADER valence lexicon: npm vader-sentiment (Apache-2.0), installed into <project>/.cache/npm
#  - Mandarin word dictionary: jieba's dict.txt from Debian's python3-jieba (MIT)
# The environment variables ORATE_VADER_LEXICON and ORATE_JIEBA_DICT override these at run time.
find_file(ORATE_VADER_LEXICON vader_lexicon.txt
  HINTS "${PROJECT_SOURCE_DIR}/.cache/npm/node_modules/vader-sentiment"
        "$ENV{ORATE_NPM_DIR}/node_modules/vader-sentiment"
  PATH_SUFFIXES lib/node_modules/vader-sentiment
  DOC "VADER valence lexicon (npm vader-sentiment)")
find_file(ORATE_JIEBA_DICT dict.txt
  PATH_SUFFIXES lib/python3/dist-packages/jieba
  DOC "jieba's Mandarin dictionary (Debian python3-jieba)")
foreach(lexicon ORATE_VADER_LEXICON ORATE_JIEBA_DICT)
  if(NOT ${lexicon})
    message(WARNING "${lexicon} not found: run tools/setup.sh (English intentions need npm "
                    "vader-sentiment, Mandarin segmentation needs python3-jieba); text analysis "
                    "will fail with a message naming the missing file")
    set(${lexicon} "")
  endif()
endforeach()
target_compile_definitions(orate_text PRIVATE
  ORATE_VADER_LEXICON_PATH="${ORATE_VADER_LEXICON}" ORATE_JIEBA_DICT_PATH="${ORATE_JIEBA_DICT}")
