orate_library(render
  SOURCES gl_context.cpp camera.cpp avatar_renderer.cpp image.cpp contact_sheet.cpp
  PUBLIC_DEPS orate::core orate::avatar
  PRIVATE_DEPS PkgConfig::EPOXY PkgConfig::STB)
