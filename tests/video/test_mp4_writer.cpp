#include <gtest/gtest.h>

extern "C" {
#include <libavcodec/avcodec.h>
#include <libavformat/avformat.h>
}

#include <cmath>
#include <filesystem>
#include <vector>

#include "orate/core/error.hpp"
#include "orate/video/mp4_writer.hpp"
#include "test_data.hpp"

namespace orate::video {
namespace {

namespace fs = std::filesystem;

struct Probe {
  std::string video_codec;
  std::string audio_codec;
  double video_seconds = 0.0;
  double audio_seconds = 0.0;
  long video_frames = 0;
  int width = 0;
  int height = 0;
};

// Reads the container back with libavformat, counting packets per stream.
Probe probe(const fs::path& file) {
  Probe out;
  AVFormatContext* format = nullptr;
  if (avformat_open_input(&format, file.string().c_str(), nullptr, nullptr) < 0) return out;
  avformat_find_stream_info(format, nullptr);
  AVPacket* packet = av_packet_alloc();
  std::vector<int64_t> end(format->nb_streams, 0);
  while (av_read_frame(format, packet) >= 0) {
    auto* stream = format->streams[packet->stream_index];
    end[packet->stream_index] = std::max(end[packet->stream_index], packet->pts + packet->duration);
    if (stream->codecpar->codec_type == AVMEDIA_TYPE_VIDEO) ++out.video_frames;
    av_packet_unref(packet);
  }
  for (unsigned i = 0; i < format->nb_streams; ++i) {
    auto* stream = format->streams[i];
    double seconds = static_cast<double>(end[i]) * av_q2d(stream->time_base);
    const char* name = avcodec_get_name(stream->codecpar->codec_id);
    if (stream->codecpar->codec_type == AVMEDIA_TYPE_VIDEO) {
      out.video_codec = name;
      out.video_seconds = seconds;
      out.width = stream->codecpar->width;
      out.height = stream->codecpar->height;
    } else if (stream->codecpar->codec_type == AVMEDIA_TYPE_AUDIO) {
      out.audio_codec = name;
      out.audio_seconds = seconds;
    }
  }
  av_packet_free(&packet);
  avformat_close_input(&format);
  return out;
}

std::vector<std::uint8_t> gradient(int width, int height, int shift) {
  std::vector<std::uint8_t> rgba(static_cast<std::size_t>(width) * height * 4);
  for (int y = 0; y < height; ++y)
    for (int x = 0; x < width; ++x) {
      auto* p = &rgba[(static_cast<std::size_t>(y) * width + x) * 4];
      p[0] = static_cast<std::uint8_t>((x + shift) & 255);
      p[1] = static_cast<std::uint8_t>(y & 255);
      p[2] = 128;
      p[3] = 255;
    }
  return rgba;
}

audio::AudioBuffer tone(double seconds) {
  audio::AudioBuffer a;
  a.samples.resize(static_cast<std::size_t>(seconds * a.sample_rate));
  for (std::size_t i = 0; i < a.samples.size(); ++i)
    a.samples[i] = 0.3f * static_cast<float>(
                              std::sin(2 * M_PI * 220.0 * static_cast<double>(i) / a.sample_rate));
  return a;
}

constexpr double kFrameSeconds = 1.0 / 30.0;

TEST(Mp4Writer, VideoAndAudioStreamsOfTheSpeechLength) {
  auto dir = test::temp_dir("mp4");
  VideoOptions options;
  options.width = 320;
  options.height = 240;
  auto speech = tone(2.0);
  {
    Mp4Writer writer(dir / "out.mp4", options, &speech);
    for (int i = 0; i < 45; ++i) writer.write_frame(gradient(320, 240, i));  // 1.5 s of frames
    writer.finish();
  }
  auto p = probe(dir / "out.mp4");
  EXPECT_EQ(p.video_codec, "h264");
  EXPECT_EQ(p.audio_codec, "aac");
  EXPECT_EQ(p.width, 320);
  EXPECT_EQ(p.height, 240);
  EXPECT_EQ(p.video_frames, 60);  // the last frame held until the speech ends
  EXPECT_NEAR(p.video_seconds, 2.0, kFrameSeconds);
  EXPECT_GE(p.audio_seconds, 2.0 - 1e-3);
  EXPECT_NEAR(p.audio_seconds, p.video_seconds, 0.1);
  // Only the target is left in the folder.
  EXPECT_EQ(std::distance(fs::directory_iterator(dir), fs::directory_iterator{}), 1);
}

TEST(Mp4Writer, AudioShorterThanVideoIsPadded) {
  auto dir = test::temp_dir("mp4-pad");
  VideoOptions options;
  options.width = 64;
  options.height = 64;
  options.bottom_up = true;
  auto speech = tone(0.5);
  Mp4Writer writer(dir / "out.mp4", options, &speech);
  for (int i = 0; i < 60; ++i) writer.write_frame(gradient(64, 64, i));
  writer.finish();
  auto p = probe(dir / "out.mp4");
  EXPECT_EQ(p.video_frames, 60);
  EXPECT_NEAR(p.audio_seconds, 2.0, 0.1);
}

TEST(Mp4Writer, SilentVideoHasNoAudioStream) {
  auto dir = test::temp_dir("mp4-silent");
  VideoOptions options;
  options.width = 64;
  options.height = 32;
  Mp4Writer writer(dir / "out.mp4", options, nullptr);
  for (int i = 0; i < 10; ++i) writer.write_frame(gradient(64, 32, i));
  writer.finish();
  auto p = probe(dir / "out.mp4");
  EXPECT_EQ(p.video_frames, 10);
  EXPECT_TRUE(p.audio_codec.empty());
}

TEST(Mp4Writer, NoFileWithoutFinish) {
  auto dir = test::temp_dir("mp4-abandon");
  VideoOptions options;
  options.width = 64;
  options.height = 64;
  {
    Mp4Writer writer(dir / "out.mp4", options, nullptr);
    writer.write_frame(gradient(64, 64, 0));
  }
  EXPECT_TRUE(fs::is_empty(dir));
}

TEST(Mp4Writer, BadInputIsRefused) {
  auto dir = test::temp_dir("mp4-bad");
  VideoOptions odd;
  odd.width = 321;
  EXPECT_THROW(Mp4Writer(dir / "a.mp4", odd, nullptr), Error);
  VideoOptions bad_fps;
  bad_fps.fps = 0;
  EXPECT_THROW(Mp4Writer(dir / "a.mp4", bad_fps, nullptr), Error);
  VideoOptions bad_preset;
  bad_preset.width = bad_preset.height = 64;
  bad_preset.preset = "warp-speed";
  EXPECT_THROW(Mp4Writer(dir / "a.mp4", bad_preset, nullptr), Error);
  VideoOptions small;
  small.width = small.height = 64;
  EXPECT_THROW(Mp4Writer(dir / "missing" / "a.mp4", small, nullptr), Error);
  {
    Mp4Writer writer(dir / "a.mp4", small, nullptr);
    EXPECT_THROW(writer.write_frame(std::vector<std::uint8_t>(10)), Error);
    EXPECT_THROW(writer.finish(), Error);  // no frames
  }
  EXPECT_TRUE(fs::is_empty(dir));
}

}  // namespace
}  // namespace orate::video
