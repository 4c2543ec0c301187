orate_library(render
  SOURCES gl_context.cpp
  PUBLIC_DEPS orate::core
  PRIVATE_DEPS PkgConfig::EPOXY)
