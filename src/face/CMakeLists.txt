orate_library(face
  SOURCES arkit.cpp face_track.cpp livelink_csv.cpp articulators.cpp coarticulation.cpp
          audio_lips.cpp articulation.cpp lip_metrics.cpp
  PUBLIC_DEPS orate::speech orate::audio)
# articulators.hpp: the parameters and ARKit mapping the two lip models share (not public).
target_include_directories(orate_face PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
