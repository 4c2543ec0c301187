orate_library(pipeline
  SOURCES analyze.cpp timeline_json.cpp animate.cpp body.cpp body_eval.cpp
  PUBLIC_DEPS orate::speech orate::audio orate::text orate::face orate::body nlohmann_json::nlohmann_json)
