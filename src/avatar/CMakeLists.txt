# PkgConfig::STB: Debian's compiled libstb, whose stb_image_write encodes the GLB writer's PNG
# textures (the library holds the implementation; no source file defines it).
orate_library(avatar
  SOURCES glb_container.cpp gltf_loader.cpp vrm.cpp avatar.cpp face_mapping.cpp info.cpp animation_export.cpp posing.cpp
          default_avatar.cpp generator/sculpt.cpp generator/body.cpp generator/head.cpp
          glb_writer.cpp
  PUBLIC_DEPS orate::core orate::motion orate::face Eigen3::Eigen
  PRIVATE_DEPS TinyGLTF::TinyGLTF nlohmann_json::nlohmann_json meshoptimizer::meshoptimizer
               PkgConfig::WEBP PkgConfig::STB)
# gltf_internal.hpp: shared by the glTF and VRM readers (not public).
target_include_directories(orate_avatar PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
# The built-in avatar's fingerprint: the code that makes it (default_avatar_fingerprint()).
orate_source_fingerprint(orate_avatar ORATE_AVATAR_GENERATOR_HASH
  default_avatar.cpp generator/sculpt.hpp generator/sculpt.cpp generator/generator.hpp
  generator/body.cpp generator/head.cpp ../motion/default_skeleton.cpp)
