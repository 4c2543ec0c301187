// A performance rendered to video, frames or a still; see render_video.hpp.
#include "orate/pipeline/render_video.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>

#include "orate/avatar/posing.hpp"
#include "orate/core/error.hpp"
#include "orate/render/gl_context.hpp"
#include "orate/render/image.hpp"

namespace orate::pipeline {
std::vector<render::Camera> shot_cameras(const avatar::Avatar& avatar,
                                         const avatar::AvatarAnimation& animation,
                                         const render::RenderOptions& options) {
  const render::Camera shot = render::frame_shot(
      avatar, options.shot, static_cast<double>(options.width) / options.height);
  const int head = avatar.humanoid.require(motion::Bone::head);
  std::vector<Eigen::Vector3f> heads;
  heads.reserve(static_cast<std::size_t>(animation.frames));
  for (int f = 0; f < animation.frames; ++f)
    heads.push_back(avatar::frame_of(avatar, animation, f).world[static_cast<std::size_t>(head)].translation());
  const Eigen::Vector3f rest = avatar.rest_world_transforms()[static_cast<std::size_t>(head)].translation();
  std::vector<render::Camera> out;
  for (const Eigen::Vector3f& offset : render::follow_head(heads, rest, animation.fps, options.shot))
    out.push_back(shot.moved(offset));
  return out;
}

video::VideoOptions video_options(const VideoRequest& request, double fps) {
  video::VideoOptions options;
  options.width = request.render.width;
  options.height = request.render.height;
  options.fps = fps;
  options.crf = request.crf;
  options.preset = request.preset;
  options.bottom_up = true;  // OpenGL reads the frames back bottom row first
  return options;
}

void render_video(const Performance& performance, const avatar::Avatar& avatar,
                  const avatar::AvatarAnimation& animation, const VideoRequest& request,
                  const std::filesystem::path& output) {
  render::check(request.render);
  const video::VideoOptions options = video_options(request, animation.fps);
  if (!request.frames_dir.empty()) {
    std::error_code error;
    std::filesystem::create_directories(request.frames_dir, error);
    if (error || !std::filesystem::is_directory(request.frames_dir))
      fail("{}: cannot make the frames folder ({})", request.frames_dir.string(),
           error ? error.message() : "a file of that name exists");
  }
  const auto context = render::GlContext::create();
  render::AvatarRenderer renderer(avatar, request.render);
  const auto shots = shot_cameras(avatar, animation, request.render);
  video::Mp4Writer writer(output, options, &performance.analysis.speech.audio);
  std::vector<avatar::PosedMesh> posed;
  std::vector<std::uint8_t> rgba(renderer.frame_bytes());
  for (int f = 0; f < animation.frames; ++f) {
    renderer.set_camera(shots[static_cast<std::size_t>(f)]);
    const avatar::AvatarFrame frame = avatar::frame_of(avatar, animation, f);
    avatar::pose_meshes(avatar, frame, posed);
    renderer.render(frame, posed, rgba);
    writer.write_frame(rgba);
    if (!request.frames_dir.empty())
      render::write_png(request.frames_dir / fmt::format("frame_{:05}.png", f + 1), options.width,
                        options.height, rgba, true);
    if (request.progress) request.progress(f + 1, animation.frames);
  }
  writer.finish();
}

void render_still(const avatar::Avatar& avatar, const avatar::AvatarAnimation& animation,
                  const render::RenderOptions& options, double seconds,
                  const std::filesystem::path& output) {
  render::check(options);
  if (!std::isfinite(seconds) || seconds < 0.0)
    fail("{}: the still's time {} is not a time in the speech", output.string(), seconds);
  if (animation.frames < 1) fail("{}: the animation has no frames", output.string());
  const int f = std::clamp(static_cast<int>(std::lround(seconds * animation.fps)), 0,
                           std::max(0, animation.frames - 1));
  const auto context = render::GlContext::create();
  render::AvatarRenderer renderer(avatar, options);
  renderer.set_camera(shot_cameras(avatar, animation, options)[static_cast<std::size_t>(f)]);
  std::vector<avatar::PosedMesh> posed;
  const avatar::AvatarFrame frame = avatar::frame_of(avatar, animation, f);
  avatar::pose_meshes(avatar, frame, posed);
  std::vector<std::uint8_t> rgba(renderer.frame_bytes());
  renderer.render(frame, posed, rgba);
  render::write_png(output, options.width, options.height, rgba, true);
}

}  // namespace orate::pipeline
