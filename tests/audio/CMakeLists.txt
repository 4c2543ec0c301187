orate_test(test_audio
  SOURCES test_audio_io.cpp test_features.cpp
  DEPS orate::audio PkgConfig::SNDFILE
  LABELS unit)
# orate_test adds tests/audio/support; the shared helpers live in tests/support.
target_include_directories(test_audio PRIVATE ${PROJECT_SOURCE_DIR}/tests/support)
