// The avatar drawn with shading that looks like a finished video, not a debug view: base colour
// textures (sRGB), a hemisphere ambient with key, fill and rim lights, filmic tone mapping and
// gamma-correct output, antialiasing (FXAA, or 4x MSAA), and a floor that fades into the background with a soft contact
// shadow under the feet. Meshes are posed on the CPU (avatar::pose_meshes) and uploaded each
// frame: on llvmpipe that is cheaper than skinning in the vertex shader (docs/render.md).
//
//   auto context = orate::render::GlContext::create();
//   orate::render::RenderOptions options;                       // 1280x720, upper shot, FXAA
//   orate::render::AvatarRenderer renderer(avatar, options);
//   auto frame = orate::avatar::frame_of(avatar, animation, f);
//   orate::avatar::pose_meshes(avatar, frame, posed);
//   std::vector<std::uint8_t> rgba(renderer.frame_bytes());
//   renderer.render(frame, posed, rgba);                         // bottom row first
//
// A GlContext must be current on the calling thread for the renderer's whole life.
#pragma once

#include <Eigen/Core>
#include <cstdint>
#include <memory>
#include <optional>
#include <span>
#include <string_view>
#include <vector>

#include "orate/avatar/avatar.hpp"
#include "orate/avatar/posing.hpp"
#include "orate/render/camera.hpp"
#include "orate/render/image.hpp"

namespace orate::render {

// FXAA smooths the edges in a post pass over the avatar's part of the frame; 4x MSAA is
// smoother still but makes llvmpipe render about 2.5x slower (docs/benchmarks.md).
enum class Antialias { none, fxaa, msaa };
std::optional<Antialias> antialias_named(std::string_view name);  // "off", "fxaa", "msaa"

struct RenderOptions {
  int width = 1280;  // [16, 7680]
  int height = 720;  // [16, 4320]
  Antialias antialias = Antialias::fxaa;
  Shot shot = Shot::upper;
  // sRGB background; with an image, the image covers the frame (scaled to fill, centred).
  Eigen::Vector3f background{0.93f, 0.93f, 0.95f};
  std::optional<Image> background_image;
  bool floor = true;  // the floor and the contact shadow
};

// Throws orate::Error naming the first option out of range.
void check(const RenderOptions& options);

class AvatarRenderer {
 public:
  // Uploads the avatar's triangles, UVs and textures. Throws orate::Error for bad options, an
  // avatar without head and hips bones (the shot is framed from them) or a shader the driver
  // refuses.
  AvatarRenderer(const avatar::Avatar& avatar, const RenderOptions& options);
  ~AvatarRenderer();
  AvatarRenderer(const AvatarRenderer&) = delete;
  AvatarRenderer& operator=(const AvatarRenderer&) = delete;

  // Draws one frame: `posed` from avatar::pose_meshes for `frame` (whose node transforms place
  // the contact shadow), read back into `rgba` (frame_bytes() bytes, bottom row first).
  void render(const avatar::AvatarFrame& frame, const std::vector<avatar::PosedMesh>& posed,
              std::span<std::uint8_t> rgba);

  std::size_t frame_bytes() const;
  // The camera starts as frame_shot(avatar, options.shot, aspect); set_camera moves it (e.g. by
  // follow_head) for the frames drawn after.
  const Camera& camera() const;
  void set_camera(const Camera& camera);
  const RenderOptions& options() const;

 struct State;

 private:
  std::unique_ptr<State> state_;
};

}  // namespace orate::render
