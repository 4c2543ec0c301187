# libstb (Debian libstb-dev) encodes the PNG test textures; libwebp and meshoptimizer encode the
# WebP and EXT_meshopt_compression cases.
find_library(ORATE_STB_LIBRARY stb REQUIRED)
orate_test(test_avatar
  SOURCES test_avatar_load.cpp test_avatar_errors.cpp test_face_mapping.cpp test_animation_export.cpp
          test_posing.cpp
  DEPS orate::avatar nlohmann_json::nlohmann_json meshoptimizer::meshoptimizer PkgConfig::WEBP
       ${ORATE_STB_LIBRARY}
  LABELS unit)
orate_test(test_avatar_data
  SOURCES test_avatar_data.cpp
  DEPS orate::avatar
  LABELS integration)
orate_test(test_glb_writer
  SOURCES test_glb_writer.cpp
  DEPS orate::avatar nlohmann_json::nlohmann_json
  LABELS unit)
orate_test(test_default_avatar
  SOURCES test_default_avatar.cpp
  DEPS orate::avatar
  LABELS unit)
