orate_library(audio
  SOURCES audio.cpp features.cpp
  PUBLIC_DEPS orate::core
  PRIVATE_DEPS PkgConfig::SNDFILE PkgConfig::SAMPLERATE PkgConfig::FFTW3F)
