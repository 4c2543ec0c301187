orate_library(video
  SOURCES mp4_writer.cpp
  PUBLIC_DEPS orate::audio
  PRIVATE_DEPS PkgConfig::LIBAV Threads::Threads)
