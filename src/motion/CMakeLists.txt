orate_library(motion
  SOURCES skeleton.cpp quaternion.cpp bvh.cpp clip.cpp analysis.cpp bone_map.cpp retarget.cpp
          ik.cpp default_skeleton.cpp
  PUBLIC_DEPS orate::core Eigen3::Eigen
  PRIVATE_DEPS nlohmann_json::nlohmann_json)
