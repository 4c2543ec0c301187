orate_library(pipeline
  SOURCES analyze.cpp timeline_json.cpp animate.cpp body.cpp body_eval.cpp lips.cpp avatar_animation.cpp render_video.cpp
          ${CMAKE_CURRENT_BINARY_DIR}/embedded_lip_model.cpp
  PUBLIC_DEPS orate::speech orate::audio orate::text orate::face orate::body orate::avatar orate::render orate::video
              nlohmann_json::nlohmann_json)
# The learned lip model's default weights (assets/models/lips.olip) are compiled in, so an
# installed binary needs no asset folder (ORATE_LIP_MODEL names other weights); CMake re-runs
# when the asset changes.
set(ORATE_LIP_MODEL_ASSET "${PROJECT_SOURCE_DIR}/assets/models/lips.olip")
set_property(DIRECTORY APPEND PROPERTY CMAKE_CONFIGURE_DEPENDS "${ORATE_LIP_MODEL_ASSET}")
file(READ "${ORATE_LIP_MODEL_ASSET}" ORATE_LIP_MODEL_HEX HEX)
string(REGEX REPLACE "([0-9a-f][0-9a-f])" "0x\\1," ORATE_LIP_MODEL_BYTES "${ORATE_LIP_MODEL_HEX}")
configure_file(embedded_lip_model.cpp.in "${CMAKE_CURRENT_BINARY_DIR}/embedded_lip_model.cpp" @ONLY)
