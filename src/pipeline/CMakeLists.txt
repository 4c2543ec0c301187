orate_library(pipeline
  SOURCES analyze.cpp timeline_json.cpp animate.cpp
  PUBLIC_DEPS orate::speech orate::audio orate::text orate::face nlohmann_json::nlohmann_json)
