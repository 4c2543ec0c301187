#include "orate/video/mp4_writer.hpp"

extern "C" {
#include <libavcodec/avcodec.h>
#include <libavformat/avformat.h>
#include <libavutil/channel_layout.h>
#include <libavutil/opt.h>
}

#include <algorithm>
#include <cmath>
#include <condition_variable>
#include <deque>
#include <exception>
#include <mutex>
#include <thread>
#include <vector>

#include "orate/core/error.hpp"
#include "orate/core/file.hpp"
#include "orate/core/handle.hpp"

namespace orate::video {

namespace {

// Frames the caller may run ahead of the encoder (each is width * height * 4 bytes).
constexpr std::size_t kQueueDepth = 4;

std::string av_error(int code) {
  char text[AV_ERROR_MAX_STRING_SIZE] = {};
  av_strerror(code, text, sizeof(text));
  return text;
}

void free_codec(AVCodecContext* context) {
  avcodec_free_context(&context);
}
void free_frame(AVFrame* frame) {
  av_frame_free(&frame);
}
void free_packet(AVPacket* packet) {
  av_packet_free(&packet);
}
void free_format(AVFormatContext* format) {
  if (format && format->pb) avio_closep(&format->pb);
  avformat_free_context(format);
}

using CodecHandle = CHandle<AVCodecContext, free_codec>;
using FrameHandle = CHandle<AVFrame, free_frame>;
using PacketHandle = CHandle<AVPacket, free_packet>;
using FormatHandle = CHandle<AVFormatContext, free_format>;

// BT.709 limited range (what players assume for HD video) in 16.16 fixed point: Y from each
// pixel, Cb and Cr from the mean of each 2x2 block. By hand because swscale's generic RGBA path
// took about 17 ms a 720p frame here, as long as the x264 encode itself; this takes about 2.
constexpr int fixed(double v) { return static_cast<int>(v * 65536.0 + (v < 0 ? -0.5 : 0.5)); }
constexpr double kLuma = 219.0 / 255.0, kChroma = 224.0 / 255.0;
constexpr int kYr = fixed(0.2126 * kLuma), kYg = fixed(0.7152 * kLuma), kYb = fixed(0.0722 * kLuma);
constexpr int kUr = fixed(-0.2126 / 1.8556 * kChroma), kUg = fixed(-0.7152 / 1.8556 * kChroma),
              kUb = fixed(0.5 * kChroma);
constexpr int kVr = fixed(0.5 * kChroma), kVg = fixed(-0.7152 / 1.5748 * kChroma),
              kVb = fixed(-0.0722 / 1.5748 * kChroma);
constexpr int kHalf = 1 << 15;

void rgba_to_yuv420(const std::uint8_t* rgba, int stride, int width, int height, AVFrame& yuv) {
  for (int y = 0; y < height; ++y) {
    const std::uint8_t* row = rgba + static_cast<std::ptrdiff_t>(y) * stride;
    std::uint8_t* luma = yuv.data[0] + static_cast<std::ptrdiff_t>(y) * yuv.linesize[0];
    for (int x = 0; x < width; ++x) {
      const std::uint8_t* p = row + 4 * x;
      luma[x] = static_cast<std::uint8_t>(16 + ((kYr * p[0] + kYg * p[1] + kYb * p[2] + kHalf) >> 16));
    }
  }
  for (int y = 0; y < height / 2; ++y) {
    const std::uint8_t* top = rgba + static_cast<std::ptrdiff_t>(2 * y) * stride;
    const std::uint8_t* bottom = top + stride;
    std::uint8_t* cb = yuv.data[1] + static_cast<std::ptrdiff_t>(y) * yuv.linesize[1];
    std::uint8_t* cr = yuv.data[2] + static_cast<std::ptrdiff_t>(y) * yuv.linesize[2];
    for (int x = 0; x < width / 2; ++x) {
      const std::uint8_t* a = top + 8 * x;
      const std::uint8_t* b = bottom + 8 * x;
      // Sums of four pixels: the 16.16 coefficients then need two more bits of shift.
      const int r = a[0] + a[4] + b[0] + b[4], g = a[1] + a[5] + b[1] + b[5],
                bl = a[2] + a[6] + b[2] + b[6];
      cb[x] = static_cast<std::uint8_t>(128 + ((kUr * r + kUg * g + kUb * bl + (kHalf << 2)) >> 18));
      cr[x] = static_cast<std::uint8_t>(128 + ((kVr * r + kVg * g + kVb * bl + (kHalf << 2)) >> 18));
    }
  }
}

}  // namespace

void check_options(const std::filesystem::path& path, const VideoOptions& o) {
  auto where = path.string();
  if (o.width < 16 || o.width > 7680 || o.width % 2)
    fail("{}: video width {} must be even and in [16, 7680]", where, o.width);
  if (o.height < 16 || o.height > 4320 || o.height % 2)
    fail("{}: video height {} must be even and in [16, 4320]", where, o.height);
  if (!(o.fps > 0.0 && o.fps <= 240.0)) fail("{}: fps {} is out of range (0, 240]", where, o.fps);
  if (o.crf < 0 || o.crf > 51) fail("{}: CRF {} is out of range [0, 51]", where, o.crf);
  if (o.audio_bitrate < 16000 || o.audio_bitrate > 320000)
    fail("{}: audio bitrate {} is out of range [16000, 320000]", where, o.audio_bitrate);
  static constexpr std::string_view kPresets[] = {"ultrafast", "superfast", "veryfast", "faster",
                                                  "fast", "medium", "slow", "slower", "veryslow"};
  if (std::find(std::begin(kPresets), std::end(kPresets), o.preset) == std::end(kPresets))
    fail("{}: unknown x264 preset '{}' (ultrafast, superfast, veryfast, faster, fast, medium, "
         "slow, slower, veryslow)", where, o.preset);
}

struct Mp4Writer::State {
  std::filesystem::path path;
  VideoOptions options;
  AtomicOutput output;
  audio::AudioBuffer audio;

  FormatHandle format;
  CodecHandle video_codec;
  CodecHandle audio_codec;
  AVStream* video_stream = nullptr;
  AVStream* audio_stream = nullptr;
  FrameHandle yuv;
  FrameHandle audio_frame;
  PacketHandle packet;
  long video_frames = 0;   // encoded so far
  long audio_samples = 0;  // encoded so far (input samples, padding included)
  std::vector<std::uint8_t> last_frame;

  std::mutex mutex;
  std::condition_variable changed;
  std::deque<std::vector<std::uint8_t>> queue;
  bool closing = false;
  bool finished = false;
  long frames_accepted = 0;
  std::exception_ptr error;
  std::thread worker;

  State(const std::filesystem::path& target, const VideoOptions& o, const audio::AudioBuffer* a)
      : path(target), options(o), output(target) {
    if (a) audio = *a;
  }

  [[noreturn]] void fail_av(const char* what, int code) {
    fail("{}: {}: {}", path.string(), what, av_error(code));
  }

  void open() {
    AVFormatContext* raw = nullptr;
    int status =
        avformat_alloc_output_context2(&raw, nullptr, "mp4", output.temp_path().string().c_str());
    if (status < 0 || !raw) fail_av("cannot create an MP4 container", status);
    format.reset(raw);
    open_video();
    if (!audio.samples.empty()) open_audio();
    status = avio_open(&format->pb, output.temp_path().string().c_str(), AVIO_FLAG_WRITE);
    if (status < 0) fail_av("cannot open for writing", status);
    AVDictionary* muxer_options = nullptr;
    av_dict_set(&muxer_options, "movflags", "+faststart", 0);
    status = avformat_write_header(format.get(), &muxer_options);
    av_dict_free(&muxer_options);
    if (status < 0) fail_av("cannot write the MP4 header", status);
    packet.reset(av_packet_alloc());
  }

  void open_video() {
    const AVCodec* codec = avcodec_find_encoder_by_name("libx264");
    if (!codec) fail("{}: this libavcodec has no H.264 encoder (libx264)", path.string());
    video_codec.reset(avcodec_alloc_context3(codec));
    auto* c = video_codec.get();
    c->width = options.width;
    c->height = options.height;
    c->framerate = av_d2q(options.fps, 100000);
    c->time_base = av_inv_q(c->framerate);
    c->pix_fmt = AV_PIX_FMT_YUV420P;
    c->color_range = AVCOL_RANGE_MPEG;
    c->colorspace = AVCOL_SPC_BT709;
    c->color_primaries = AVCOL_PRI_BT709;
    c->color_trc = AVCOL_TRC_BT709;
    c->thread_count = 0;  // x264 picks its own; it overlaps the caller's rendering
    if (format->oformat->flags & AVFMT_GLOBALHEADER) c->flags |= AV_CODEC_FLAG_GLOBAL_HEADER;
    if (av_opt_set(c->priv_data, "preset", options.preset.c_str(), 0) < 0)
      fail("{}: unknown x264 preset '{}'", path.string(), options.preset);
    av_opt_set_double(c->priv_data, "crf", options.crf, 0);
    int status = avcodec_open2(c, codec, nullptr);
    if (status < 0) fail_av("cannot open the H.264 encoder", status);
    video_stream = avformat_new_stream(format.get(), nullptr);
    avcodec_parameters_from_context(video_stream->codecpar, c);
    video_stream->time_base = c->time_base;
    video_stream->avg_frame_rate = c->framerate;

    yuv.reset(av_frame_alloc());
    yuv->format = AV_PIX_FMT_YUV420P;
    yuv->width = options.width;
    yuv->height = options.height;
    if (av_frame_get_buffer(yuv.get(), 0) < 0) fail("{}: out of memory", path.string());
  }

  void open_audio() {
    const AVCodec* codec = avcodec_find_encoder(AV_CODEC_ID_AAC);
    if (!codec) fail("{}: this libavcodec has no AAC encoder", path.string());
    audio_codec.reset(avcodec_alloc_context3(codec));
    auto* c = audio_codec.get();
    c->sample_fmt = AV_SAMPLE_FMT_FLTP;
    c->sample_rate = audio.sample_rate;
    av_channel_layout_default(&c->ch_layout, 1);
    c->bit_rate = options.audio_bitrate;
    c->time_base = AVRational{1, audio.sample_rate};
    if (format->oformat->flags & AVFMT_GLOBALHEADER) c->flags |= AV_CODEC_FLAG_GLOBAL_HEADER;
    int status = avcodec_open2(c, codec, nullptr);
    if (status < 0) fail_av("cannot open the AAC encoder", status);
    audio_stream = avformat_new_stream(format.get(), nullptr);
    avcodec_parameters_from_context(audio_stream->codecpar, c);
    audio_stream->time_base = c->time_base;
    audio_frame.reset(av_frame_alloc());
    audio_frame->format = AV_SAMPLE_FMT_FLTP;
    audio_frame->nb_samples = c->frame_size;
    audio_frame->sample_rate = c->sample_rate;
    av_channel_layout_copy(&audio_frame->ch_layout, &c->ch_layout);
    if (av_frame_get_buffer(audio_frame.get(), 0) < 0) fail("{}: out of memory", path.string());
  }

  // Sends one frame (or the flush signal) and writes every packet the encoder returns.
  void encode(AVCodecContext* codec, AVStream* stream, AVFrame* frame) {
    int status = avcodec_send_frame(codec, frame);
    if (status < 0) fail_av("encoding failed", status);
    while (true) {
      status = avcodec_receive_packet(codec, packet.get());
      if (status == AVERROR(EAGAIN) || status == AVERROR_EOF) return;
      if (status < 0) fail_av("encoding failed", status);
      av_packet_rescale_ts(packet.get(), codec->time_base, stream->time_base);
      packet->stream_index = stream->index;
      status = av_interleaved_write_frame(format.get(), packet.get());
      if (status < 0) fail_av("cannot write (disk full?)", status);
    }
  }

  void encode_video(const std::vector<std::uint8_t>& rgba) {
    if (av_frame_make_writable(yuv.get()) < 0) fail("{}: out of memory", path.string());
    const int stride = options.width * 4;
    const std::uint8_t* source = rgba.data();
    int source_stride = stride;
    if (options.bottom_up) {
      source += static_cast<std::size_t>(options.height - 1) * stride;
      source_stride = -stride;
    }
    rgba_to_yuv420(source, source_stride, options.width, options.height, *yuv);
    yuv->pts = video_frames++;
    encode(video_codec.get(), video_stream, yuv.get());
  }

  // Encodes audio up to `samples` input samples, padding with silence past the speech's end.
  void encode_audio_until(long samples) {
    if (!audio_codec) return;
    const int frame_size = audio_codec->frame_size;
    while (audio_samples + frame_size <= samples) {
      if (av_frame_make_writable(audio_frame.get()) < 0) fail("{}: out of memory", path.string());
      auto* out = reinterpret_cast<float*>(audio_frame->data[0]);
      for (int i = 0; i < frame_size; ++i) {
        long index = audio_samples + i;
        out[i] = index < static_cast<long>(audio.samples.size()) ? audio.samples[index] : 0.0f;
      }
      audio_frame->pts = audio_samples;
      audio_samples += frame_size;
      encode(audio_codec.get(), audio_stream, audio_frame.get());
    }
  }

  long audio_samples_for(long frames) const {
    return static_cast<long>(
        std::ceil(static_cast<double>(frames) / options.fps * audio.sample_rate));
  }

  void run() {
    try {
      while (true) {
        std::vector<std::uint8_t> frame;
        {
          std::unique_lock lock(mutex);
          changed.wait(lock, [&] { return !queue.empty() || closing; });
          if (queue.empty()) break;
          frame = std::move(queue.front());
          queue.pop_front();
        }
        changed.notify_all();
        encode_video(frame);
        encode_audio_until(audio_samples_for(video_frames));
        last_frame = std::move(frame);
      }
    } catch (...) {
      std::lock_guard lock(mutex);
      error = std::current_exception();
      queue.clear();
    }
    changed.notify_all();
  }

  void close_streams() {
    if (video_frames == 0) fail("{}: no video frames were written", path.string());
    // Hold the last frame while speech goes on: the speech is never cut short.
    while (static_cast<double>(video_frames) / options.fps < audio.duration())
      encode_video(last_frame);
    if (audio_codec) {
      const int frame_size = audio_codec->frame_size;
      long total = audio_samples_for(video_frames);
      total = (total + frame_size - 1) / frame_size * frame_size;
      encode_audio_until(total);
      encode(audio_codec.get(), audio_stream, nullptr);
    }
    encode(video_codec.get(), video_stream, nullptr);
    int status = av_write_trailer(format.get());
    if (status < 0) fail_av("cannot finish the MP4 (disk full?)", status);
    status = avio_closep(&format->pb);
    if (status < 0) fail_av("cannot close the file (disk full?)", status);
  }

  void stop_worker() {
    {
      std::lock_guard lock(mutex);
      closing = true;
    }
    changed.notify_all();
    if (worker.joinable()) worker.join();
  }

  void rethrow_error() {
    std::lock_guard lock(mutex);
    if (error) std::rethrow_exception(error);
  }
};

Mp4Writer::Mp4Writer(const std::filesystem::path& path, const VideoOptions& options,
                     const audio::AudioBuffer* audio) {
  check_options(path, options);
  // libav logs encoder statistics to stderr; orate reports failures itself.
  static std::once_flag quiet;
  std::call_once(quiet, [] { av_log_set_level(AV_LOG_ERROR); });
  if (audio && !audio->samples.empty() && audio->sample_rate <= 0)
    fail("{}: audio has no sample rate", path.string());
  state_ = std::make_unique<State>(path, options, audio);
  state_->open();
  state_->worker = std::thread([state = state_.get()] { state->run(); });
}

Mp4Writer::~Mp4Writer() {
  if (state_) state_->stop_worker();
}

void Mp4Writer::write_frame(std::span<const std::uint8_t> rgba) {
  auto& s = *state_;
  const std::size_t expected = static_cast<std::size_t>(s.options.width) * s.options.height * 4;
  if (rgba.size() != expected)
    fail("{}: frame has {} bytes, expected {} ({}x{} RGBA)", s.path.string(), rgba.size(), expected,
         s.options.width, s.options.height);
  if (s.finished) fail("{}: frame written after finish()", s.path.string());
  std::unique_lock lock(s.mutex);
  s.changed.wait(lock, [&] { return s.queue.size() < kQueueDepth || s.error; });
  if (s.error) std::rethrow_exception(s.error);
  s.queue.emplace_back(rgba.begin(), rgba.end());
  ++s.frames_accepted;
  lock.unlock();
  s.changed.notify_all();
}

void Mp4Writer::finish() {
  auto& s = *state_;
  if (s.finished) return;
  s.stop_worker();
  s.rethrow_error();
  s.close_streams();
  s.output.commit();
  s.finished = true;
}

long Mp4Writer::frames_written() const {
  std::lock_guard lock(state_->mutex);
  return state_->frames_accepted;
}

}  // namespace orate::video
