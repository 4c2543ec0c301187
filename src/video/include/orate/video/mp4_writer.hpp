// MP4 video (H.264, yuv420p) with the speech muxed in (AAC), written frame by frame.
//
//   orate::video::VideoOptions options;              // 1280x720, 30 fps, CRF 20
//   orate::video::Mp4Writer writer("out.mp4", options, &speech_audio);
//   for (...) writer.write_frame(rgba_pixels);       // width*height*4 bytes, top row first
//   writer.finish();                                 // pads audio/video to one length, renames
//
// Encoding runs on a worker thread, so the caller renders frame n+1 while frame n is encoded.
// Nothing is left at the target path unless finish() succeeds: the file is written beside it under
// a temporary name and renamed at the end.
#pragma once

#include <cstdint>
#include <filesystem>
#include <memory>
#include <span>
#include <string>

#include "orate/audio/audio.hpp"

namespace orate::video {

struct VideoOptions {
  int width = 1280;                 // pixels, even, [16, 7680]
  int height = 720;                 // pixels, even, [16, 4320]
  double fps = 30.0;                // (0, 240]
  int crf = 20;                     // x264 constant rate factor, [0, 51]; lower is better
  std::string preset = "veryfast";  // x264 preset: ultrafast ... veryslow
  int audio_bitrate = 96000;        // bits per second, [16000, 320000]
  bool bottom_up = false;           // rows arrive bottom row first (OpenGL read-back)
};

// Throws orate::Error naming `path` for options out of range (Mp4Writer checks them too; this lets
// a caller refuse bad options before hours of work).
void check_options(const std::filesystem::path& path, const VideoOptions& options);

class Mp4Writer {
 public:
  // `audio` may be null (a silent video); it is copied. Throws orate::Error naming the path for an
  // unwritable target, invalid options, or an encoder the local libavcodec lacks.
  Mp4Writer(const std::filesystem::path& path, const VideoOptions& options,
            const audio::AudioBuffer* audio);
  ~Mp4Writer();  // without finish(): stops the worker and removes the temporary file
  Mp4Writer(const Mp4Writer&) = delete;
  Mp4Writer& operator=(const Mp4Writer&) = delete;

  // RGBA, 8 bits per channel, width * height * 4 bytes. Blocks while the encoder is several frames
  // behind. Throws orate::Error if encoding failed (disk full, ...).
  void write_frame(std::span<const std::uint8_t> rgba);

  // Flushes the encoders; when the audio is longer than the frames written the last frame is held
  // until it ends, and audio shorter than the video is padded with silence. Then renames the file
  // onto the target.
  void finish();

  long frames_written() const;

 private:
  struct State;
  std::unique_ptr<State> state_;
};

}  // namespace orate::video
