// A performance rendered on an avatar: the video (MP4, H.264 + AAC with the speech), PNG frames,
// or one still.
//
//   auto animation = orate::pipeline::avatar_animation(performance, avatar);
//   orate::pipeline::VideoRequest request;                 // 1280x720, upper shot, CRF 20
//   request.frames_dir = "frames";                         // optional: every frame as PNG too
//   orate::pipeline::render_video(performance, avatar, animation, request, "out.mp4");
//   orate::pipeline::render_still(avatar, animation, request.render, 1.5, "still.png");
//   orate::pipeline::render_word_sheet(performance, avatar, animation, small, 4, "words.png");
//
// Frame f of the video is frame f of the animation (its fps is the video's); the speech is muxed
// in from time 0 and the video lasts as long as the longer of the two (video::Mp4Writer pads).
// Rendering runs on this thread (llvmpipe spreads it over the cores) while the encoder works on
// its own.
#pragma once

#include <filesystem>
#include <functional>
#include <vector>

#include "orate/avatar/animation_export.hpp"
#include "orate/pipeline/animate.hpp"
#include "orate/render/avatar_renderer.hpp"
#include "orate/video/mp4_writer.hpp"

namespace orate::pipeline {

struct VideoRequest {
  render::RenderOptions render;
  int crf = 20;                     // x264 constant rate factor [0, 51]
  std::string preset = "veryfast";  // x264 preset
  std::filesystem::path frames_dir;  // when set: frame_00001.png ... there as well
  // Called after each frame with (frames done, frames in all).
  std::function<void(long, long)> progress;
};

// The encoder's options for a request at `fps` (what render_video writes with; a caller checks
// them with video::check_options before the work starts).
video::VideoOptions video_options(const VideoRequest& request, double fps);

// Throws orate::Error for bad options, no OpenGL, an unwritable output or frames folder, or an
// encoder failure (disk full); nothing is left at `output` then.
void render_video(const Performance& performance, const avatar::Avatar& avatar,
                  const avatar::AvatarAnimation& animation, const VideoRequest& request,
                  const std::filesystem::path& output);

// The camera of every frame of the animation: the shot framed for the image's aspect, following
// the head (render::follow_head). render_video and render_still draw with these.
std::vector<render::Camera> shot_cameras(const avatar::Avatar& avatar,
                                         const avatar::AvatarAnimation& animation,
                                         const render::RenderOptions& options);

// The frame nearest `seconds` (clamped to the animation) as a PNG.
void render_still(const avatar::Avatar& avatar, const avatar::AvatarAnimation& animation,
                  const render::RenderOptions& options, double seconds,
                  const std::filesystem::path& output);

// A contact sheet of the performance at its semantic words: for each timed semantic tag, the
// frame at the stroke of the gesture performing it (its word's stroke, "no gesture", when the
// body performs none), a tile of `options`' size labelled with the word, its kind and the time,
// `columns` a row (fewer when there are fewer tags). Throws orate::Error when the speech has no
// timed semantic tags, or as render_still.
void render_word_sheet(const Performance& performance, const avatar::Avatar& avatar,
                       const avatar::AvatarAnimation& animation,
                       const render::RenderOptions& options, int columns,
                       const std::filesystem::path& output);

}  // namespace orate::pipeline
