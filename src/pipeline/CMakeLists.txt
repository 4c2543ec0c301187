orate_library(pipeline
  SOURCES analyze.cpp timeline_json.cpp animate.cpp body.cpp body_eval.cpp lips.cpp
  PUBLIC_DEPS orate::speech orate::audio orate::text orate::face orate::body nlohmann_json::nlohmann_json)
# The learned lip model's default weights, read at run time (ORATE_LIP_MODEL overrides).
target_compile_definitions(orate_pipeline PRIVATE
  ORATE_DEFAULT_LIP_MODEL="${PROJECT_SOURCE_DIR}/assets/models/lips.olip")
