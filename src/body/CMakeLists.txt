orate_library(body
  SOURCES annotation.cpp motion_database.cpp database_file.cpp segmentation.cpp graph.cpp build.cpp
    retrieval.cpp synthesis.cpp evaluate.cpp gesture_pose.cpp gesture_library.cpp
    gesture_realiser.cpp readability.cpp
  PUBLIC_DEPS orate::motion orate::text orate::core
  PRIVATE_DEPS nlohmann_json::nlohmann_json)
