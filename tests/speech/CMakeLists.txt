orate_test(test_speech
  SOURCES test_phonemes.cpp test_tts.cpp test_align.cpp test_pocketsphinx.cpp
  DEPS orate::speech LABELS integration)
target_include_directories(test_speech PRIVATE ${PROJECT_SOURCE_DIR}/src/speech)
