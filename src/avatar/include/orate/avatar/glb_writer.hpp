// Writing an in-memory Avatar as a self-contained GLB (glTF 2.0 binary), e.g. a generated one, so
// that load_avatar, the Khronos glTF validator and three.js's GLTFLoader read it back
// (docs/avatar.md, "Writing a GLB").
//
//   orate::avatar::Avatar avatar = make_avatar();                  // nodes, meshes, skins, ...
//   orate::avatar::write_avatar_glb(avatar, "avatar.glb");         // no file left on failure
//   std::vector<std::uint8_t> glb = orate::avatar::avatar_glb_bytes(avatar);  // the same bytes
//
// What is written: nodes (name, TRS without the identity parts, children), the scene of
// Avatar::scene_roots (every root node when empty), one glTF mesh per Avatar::Mesh on the node
// Mesh::node names (Node::mesh is not read; load_avatar lists meshes in node order), with the
// skin when Mesh::skin >= 0, primitives with POSITION (min/max), NORMAL
// (renormalised), TEXCOORD_0, JOINTS_0 (unsigned byte or short), WEIGHTS_0 (float, rows summing to
// 1), triangle indices (unsigned short below 65536 vertices, else unsigned int), the material, and
// the morph targets' POSITION (min/max) and NORMAL deltas, their names as mesh.extras.targetNames
// and the default weights; skins (joints, inverse bind matrices, skeleton); materials
// (metallic-roughness factors, base colour and normal textures, alpha mode, double-sided); every
// texture as a PNG image (re-encoded from the RGBA8 pixels) with one linear, repeating sampler.
// Not written: VRM expressions and the humanoid map (the loader maps known rig names again),
// and Avatar::extensions_used (no extension is written).
//
// An avatar the file could not carry faithfully is refused with an orate::Error naming the file
// and the mesh, node, skin, material or texture: attribute arrays of different lengths, an index
// or joint out of range, a morph target with the wrong vertex count, a non-finite value, a
// zero-length normal, a vertex whose weights are all zero or one negative.
#pragma once

#include <cstdint>
#include <filesystem>
#include <string>
#include <vector>

#include "orate/avatar/avatar.hpp"

namespace orate::avatar {

struct GlbWriteOptions {
  std::string generator = "orate";  // asset.generator
  // Morph target deltas as sparse accessors (only the vertices that move, over implicit zeros)
  // whenever that is smaller than the dense array; a target attribute that is zero everywhere
  // then stores no data at all. Default true; false writes every delta densely.
  bool sparse_targets = true;
};

// Writes the avatar to `path` through a temporary file beside it, renamed at the end.
void write_avatar_glb(const Avatar& avatar, const std::filesystem::path& path,
                      const GlbWriteOptions& options = {});

// The GLB file's bytes; errors name Avatar::source (or "avatar" when it is empty).
std::vector<std::uint8_t> avatar_glb_bytes(const Avatar& avatar,
                                           const GlbWriteOptions& options = {});

}  // namespace orate::avatar
