orate_test(test_audio
  SOURCES test_audio_io.cpp test_features.cpp
  DEPS orate::audio PkgConfig::SNDFILE
  LABELS unit)
