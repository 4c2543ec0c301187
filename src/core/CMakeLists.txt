orate_library(core
  SOURCES file.cpp utf8.cpp log.cpp strings.cpp progress.cpp
  PUBLIC_DEPS fmt::fmt spdlog::spdlog)
