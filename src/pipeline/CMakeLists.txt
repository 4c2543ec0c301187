# Assets compiled in, so an installed binary needs no asset folder; CMake re-runs when one
# changes. Each becomes `std::string orate::pipeline::detail::FUNCTION()` in OUTPUT.
function(orate_embed_asset asset function output)
  set_property(DIRECTORY APPEND PROPERTY CMAKE_CONFIGURE_DEPENDS "${asset}")
  file(READ "${asset}" hex HEX)
  string(REGEX REPLACE "([0-9a-f][0-9a-f])" "0x\\1," ORATE_ASSET_BYTES "${hex}")
  file(RELATIVE_PATH ORATE_ASSET_SOURCE "${PROJECT_SOURCE_DIR}" "${asset}")
  set(ORATE_ASSET_FUNCTION "${function}")
  configure_file(embedded_asset.cpp.in "${output}" @ONLY)
endfunction()
# The learned lip model's default weights (ORATE_LIP_MODEL names other weights) and the
# built-in gesture library the default motion database is made from.
orate_embed_asset("${PROJECT_SOURCE_DIR}/assets/models/lips.olip" embedded_lip_model
                  "${CMAKE_CURRENT_BINARY_DIR}/embedded_lip_model.cpp")
orate_embed_asset("${PROJECT_SOURCE_DIR}/assets/gestures/library.json" embedded_gesture_library
                  "${CMAKE_CURRENT_BINARY_DIR}/embedded_gesture_library.cpp")

orate_library(pipeline
  SOURCES analyze.cpp timeline_json.cpp animate.cpp body.cpp body_eval.cpp lips.cpp avatar_animation.cpp render_video.cpp gesture_sheet.cpp
          default_motion_database.cpp default_avatar.cpp
          ${CMAKE_CURRENT_BINARY_DIR}/embedded_lip_model.cpp
          ${CMAKE_CURRENT_BINARY_DIR}/embedded_gesture_library.cpp
  PUBLIC_DEPS orate::speech orate::audio orate::text orate::face orate::body orate::avatar orate::render orate::video
              nlohmann_json::nlohmann_json)
# The built-in motion database's fingerprint: the code that realises and builds it (its cached
# copy is named by it and the library's hash).
orate_source_fingerprint(orate_pipeline ORATE_GESTURE_DATABASE_HASH
  default_motion_database.cpp ../body/gesture_pose.cpp ../body/gesture_library.cpp
  ../body/gesture_realiser.cpp ../body/build.cpp ../body/segmentation.cpp ../body/annotation.cpp
  ../body/graph.cpp ../body/database_file.cpp ../motion/default_skeleton.cpp)
