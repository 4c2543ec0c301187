orate_library(text
  SOURCES tokenize.cpp
  PUBLIC_DEPS orate::core)
