orate_library(face
  SOURCES arkit.cpp face_track.cpp livelink_csv.cpp articulators.cpp coarticulation.cpp
          audio_lips.cpp articulation.cpp lip_metrics.cpp upper_face.cpp eyes.cpp expression.cpp
          fusion.cpp ${CMAKE_CURRENT_BINARY_DIR}/embedded_expressions.cpp
          lip_model.cpp upper_face_model.cpp transformer.cpp track_comparison.cpp
  PUBLIC_DEPS orate::speech orate::audio
  PRIVATE_DEPS Eigen3::Eigen nlohmann_json::nlohmann_json)
# Not public: articulators.hpp (the parameters and ARKit mapping the two lip models share),
# transformer.hpp (the weights-file and network pieces of the two learned models), pitch.hpp.
target_include_directories(orate_face PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
# The expression library (assets/expressions.json) is compiled in, so an installed binary needs
# no asset folder; CMake re-runs when the asset changes.
set(ORATE_EXPRESSIONS_ASSET "${PROJECT_SOURCE_DIR}/assets/expressions.json")
set_property(DIRECTORY APPEND PROPERTY CMAKE_CONFIGURE_DEPENDS "${ORATE_EXPRESSIONS_ASSET}")
file(READ "${ORATE_EXPRESSIONS_ASSET}" ORATE_EXPRESSIONS_JSON)
configure_file(embedded_expressions.cpp.in "${CMAKE_CURRENT_BINARY_DIR}/embedded_expressions.cpp"
  @ONLY)
