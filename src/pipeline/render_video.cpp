// A performance rendered to video, frames or a still; see render_video.hpp.
#include "orate/pipeline/render_video.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <memory>
#include <optional>

#include "orate/avatar/posing.hpp"
#include "orate/core/error.hpp"
#include "orate/render/contact_sheet.hpp"
#include "orate/render/gl_context.hpp"
#include "orate/render/image.hpp"

namespace orate::pipeline {
std::vector<render::Camera> shot_cameras(const avatar::Avatar& avatar,
                                         const avatar::AvatarAnimation& animation,
                                         const render::RenderOptions& options) {
  // The hands and their fingertips through the whole animation: the shot is framed to hold them
  // (render::frame_shot's reach), so a raised hand stays in frame on any avatar.
  struct Reached {
    int node;
    bool finger;  // a distal finger bone: its tip counts too
  };
  std::vector<Reached> reached;
  for (const motion::Bone bone :
       {motion::Bone::left_hand, motion::Bone::right_hand, motion::Bone::left_index_distal,
        motion::Bone::right_index_distal, motion::Bone::left_middle_distal,
        motion::Bone::right_middle_distal, motion::Bone::left_little_distal,
        motion::Bone::right_little_distal})
    if (const auto node = avatar.humanoid.find(bone)) reached.push_back({*node, motion::is_finger(bone)});
  const int head = avatar.humanoid.require(motion::Bone::head);
  std::vector<Eigen::Vector3f> heads, reach;
  heads.reserve(static_cast<std::size_t>(animation.frames));
  for (int f = 0; f < animation.frames; ++f) {
    const avatar::AvatarFrame frame = avatar::frame_of(avatar, animation, f);
    heads.push_back(frame.world[static_cast<std::size_t>(head)].translation());
    for (const Reached& r : reached) {
      const Eigen::Vector3f at = frame.world[static_cast<std::size_t>(r.node)].translation();
      reach.push_back(at);
      // A distal bone's joint is the last knuckle: its tip lies about a bone length on.
      const int parent = avatar.nodes[static_cast<std::size_t>(r.node)].parent;
      if (r.finger && parent >= 0)
        reach.push_back(2.0f * at - frame.world[static_cast<std::size_t>(parent)].translation());
    }
  }
  const render::Camera shot = render::frame_shot(
      avatar, options.shot, static_cast<double>(options.width) / options.height, reach);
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

namespace {

int frame_at(const avatar::AvatarAnimation& animation, double seconds) {
  return std::clamp(static_cast<int>(std::lround(seconds * animation.fps)), 0,
                    std::max(0, animation.frames - 1));
}

// Draws frames of the animation one after the other with the shot's cameras.
class FrameDrawer {
 public:
  FrameDrawer(const avatar::Avatar& avatar, const avatar::AvatarAnimation& animation,
              const render::RenderOptions& options)
      : avatar_(avatar), animation_(animation), context_(render::GlContext::create()),
        renderer_(avatar, options), shots_(shot_cameras(avatar, animation, options)),
        rgba_(renderer_.frame_bytes()) {}
  const std::vector<std::uint8_t>& draw(int f) {
    renderer_.set_camera(shots_[static_cast<std::size_t>(f)]);
    const avatar::AvatarFrame frame = avatar::frame_of(avatar_, animation_, f);
    avatar::pose_meshes(avatar_, frame, posed_);
    renderer_.render(frame, posed_, rgba_);
    return rgba_;
  }

 private:
  const avatar::Avatar& avatar_;
  const avatar::AvatarAnimation& animation_;
  std::unique_ptr<render::GlContext> context_;
  render::AvatarRenderer renderer_;
  std::vector<render::Camera> shots_;
  std::vector<avatar::PosedMesh> posed_;
  std::vector<std::uint8_t> rgba_;
};

}  // namespace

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
  FrameDrawer drawer(avatar, animation, request.render);
  video::Mp4Writer writer(output, options, &performance.analysis.speech.audio);
  for (int f = 0; f < animation.frames; ++f) {
    const std::vector<std::uint8_t>& rgba = drawer.draw(f);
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
  FrameDrawer drawer(avatar, animation, options);
  render::write_png(output, options.width, options.height, drawer.draw(frame_at(animation, seconds)),
                    true);
}

void render_word_sheet(const Performance& performance, const avatar::Avatar& avatar,
                       const avatar::AvatarAnimation& animation,
                       const render::RenderOptions& options, int columns,
                       const std::filesystem::path& output) {
  render::check(options);
  if (animation.frames < 1) fail("{}: the animation has no frames", output.string());
  // Each timed tag at the stroke of the gesture performing it (the body plan's node for it), or
  // at its word's when no gesture does.
  std::vector<double> times;
  std::vector<std::string> labels;
  for (std::size_t t = 0; t < performance.analysis.semantic.size(); ++t) {
    const TimedSemanticTag& tag = performance.analysis.semantic[t];
    if (!tag.timed) continue;
    std::optional<double> performed;
    if (const auto& body = performance.body)
      for (std::size_t i = 0; i < body->plan.nodes.size(); ++i)
        if (const auto cue = body->plan.nodes[i].cue; cue && body->cue_tags.at(*cue) == t)
          performed = body->sources.at(i).stroke;
    times.push_back(performed.value_or(tag.stroke));
    labels.push_back(fmt::format("{} ({}) {:.1f} s{}", tag.word, text::to_string(tag.tag.kind),
                                 times.back(), performed ? "" : ", no gesture"));
  }
  if (times.empty()) fail("{}: the speech has no semantic words to show", output.string());
  render::ContactSheet sheet(options.width, options.height,
                             std::min(columns, static_cast<int>(times.size())), labels);
  FrameDrawer drawer(avatar, animation, options);
  for (std::size_t i = 0; i < times.size(); ++i)
    sheet.place(static_cast<int>(i), drawer.draw(frame_at(animation, times[i])), options.width,
                options.height, 0, 0);
  const render::Image& image = sheet.image();
  render::write_png(output, image.width, image.height, image.rgba, false);
}

}  // namespace orate::pipeline
