orate_library(pipeline
  SOURCES analyze.cpp timeline_json.cpp
  PUBLIC_DEPS orate::speech orate::audio orate::text nlohmann_json::nlohmann_json)
