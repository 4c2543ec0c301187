#include "orate/audio/audio.hpp"

#include <samplerate.h>
#include <sndfile.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <memory>
#include <string>
#include <system_error>

#include "orate/core/error.hpp"
#include "orate/core/file.hpp"
#include "orate/core/handle.hpp"
#include "orate/core/log.hpp"

namespace orate::audio {

namespace fs = std::filesystem;

namespace {

// SRC_SINC_BEST_QUALITY is too slow for long inputs: on the 2-core reference machine it takes
// 2.9 s per minute of 44.1 kHz mono (20x real time), MEDIUM 0.9 s, FASTEST 0.19 s. MEDIUM is flat
// to 6.8 kHz at a 16 kHz output and -2 dB at 7.2 kHz (FASTEST is already -9 dB at 6.8 kHz, which
// would dull the top mel bands). See bench/bench_features.cpp.
constexpr int kConverter = SRC_SINC_MEDIUM_QUALITY;

// Frames read from the decoder and fed to the resampler at a time: bounds memory for long inputs
// (a two-hour 96 kHz stereo file is never held at its source rate).
constexpr sf_count_t kChunkFrames = 1 << 16;

// libsamplerate accepts conversion ratios in [1/256, 256].
constexpr double kMaxRatio = 256.0;

using SndfileHandle = CHandle<SNDFILE, sf_close>;
using SrcHandle = CHandle<SRC_STATE, src_delete>;

float finite_or_zero(float sample) {
  return std::isfinite(sample) ? sample : 0.0f;
}

std::size_t expected_output_length(std::size_t input_length, double ratio) {
  return static_cast<std::size_t>(std::llround(static_cast<double>(input_length) * ratio));
}

// Streams mono samples through libsamplerate. `what` names the input in error messages.
class StreamResampler {
 public:
  StreamResampler(int source_rate, int target_rate, const std::string& what)
      : ratio_(static_cast<double>(target_rate) / source_rate), what_(what) {
    if (ratio_ > kMaxRatio || ratio_ < 1.0 / kMaxRatio)
      fail("{}: cannot resample from {} Hz to {} Hz (ratio beyond 1:{})", what_, source_rate,
           target_rate, kMaxRatio);
    int error = 0;
    state_.reset(src_new(kConverter, 1, &error));
    if (!state_) fail("{}: cannot start the resampler: {}", what_, src_strerror(error));
  }

  double ratio() const { return ratio_; }

  // Converts `input` (all of it) and appends to `output`; `last` flushes the filter's tail.
  void process(const float* input, std::size_t count, bool last, std::vector<float>& output) {
    std::size_t consumed = 0;
    for (;;) {
      const std::size_t room =
          static_cast<std::size_t>(std::ceil(static_cast<double>(count - consumed) * ratio_)) +
          1024;
      const std::size_t old_size = output.size();
      output.resize(old_size + room);
      SRC_DATA data{};
      data.data_in = input + consumed;
      data.input_frames = static_cast<long>(count - consumed);
      data.data_out = output.data() + old_size;
      data.output_frames = static_cast<long>(room);
      data.src_ratio = ratio_;
      data.end_of_input = last ? 1 : 0;
      if (int error = src_process(state_.get(), &data); error != 0)
        fail("{}: resampling failed: {}", what_, src_strerror(error));
      output.resize(old_size + static_cast<std::size_t>(data.output_frames_gen));
      consumed += static_cast<std::size_t>(data.input_frames_used);
      const bool input_done = consumed >= count;
      if (input_done && (!last || data.output_frames_gen == 0)) return;
    }
  }

 private:
  SrcHandle state_;
  double ratio_;
  std::string what_;
};

// The resampler's output length drifts by a sample or two from the exact ratio; pin it so that
// durations are exact (a caller comparing frame counts must not see 0.99999 s for 1 s).
void fit_length(std::vector<float>& samples, std::size_t length) {
  samples.resize(length, 0.0f);
}

// libsndfile quietly shortens a RIFF/data chunk that runs past the end of the file and notes it in
// its log as "... (should be N)"; that note is the only sign of a truncated WAV.
bool header_disagrees_with_length(SNDFILE* sndfile) {
  std::string log_text(4096, '\0');
  sf_command(sndfile, SFC_GET_LOG_INFO, log_text.data(), static_cast<int>(log_text.size()));
  return log_text.find("(should be") != std::string::npos;
}

}  // namespace

AudioBuffer load_audio(const fs::path& file, int target_rate) {
  const std::string name = file.string();
  if (target_rate <= 0) fail("{}: target sample rate {} Hz must be positive", name, target_rate);

  std::error_code ec;
  if (!fs::exists(file, ec)) fail("{}: audio file not found", name);
  if (fs::is_directory(file, ec)) fail("{}: is a directory, expected an audio file", name);
  const auto bytes = fs::file_size(file, ec);
  if (ec) fail("{}: cannot read audio file: {}", name, ec.message());
  if (bytes == 0) fail("{}: audio file is empty (0 bytes)", name);

  SF_INFO info{};
  SndfileHandle sndfile(sf_open(name.c_str(), SFM_READ, &info));
  if (!sndfile) fail("{}: cannot decode audio: {}", name, sf_strerror(nullptr));
  if (info.channels <= 0 || info.samplerate <= 0)
    fail("{}: invalid audio header ({} channels, {} Hz)", name, info.channels, info.samplerate);
  // Unknown-length streams report SF_COUNT_MAX; the limit is then enforced while reading.
  const bool length_known = info.frames != SF_COUNT_MAX;
  if (length_known && info.frames <= 0) fail("{}: audio file contains no audio frames", name);
  const auto max_frames = static_cast<sf_count_t>(kMaxInputSeconds * info.samplerate);
  auto too_long = [&](sf_count_t frames) {
    fail("{}: audio is {:.0f} s long, more than the limit of {:.0f} s", name,
         static_cast<double>(frames) / info.samplerate, kMaxInputSeconds);
  };
  if (length_known && info.frames > max_frames) too_long(info.frames);

  const bool convert = info.samplerate != target_rate;
  std::unique_ptr<StreamResampler> resampler;
  if (convert) resampler = std::make_unique<StreamResampler>(info.samplerate, target_rate, name);

  AudioBuffer result;
  result.sample_rate = target_rate;
  if (length_known) {
    const double scale = convert ? resampler->ratio() : 1.0;
    result.samples.reserve(expected_output_length(static_cast<std::size_t>(info.frames), scale) +
                           1024);
  }

  const auto channels = static_cast<std::size_t>(info.channels);
  std::vector<float> interleaved(static_cast<std::size_t>(kChunkFrames) * channels);
  std::vector<float> mono(static_cast<std::size_t>(kChunkFrames));
  sf_count_t total = 0;
  for (;;) {
    const sf_count_t got = sf_readf_float(sndfile.get(), interleaved.data(), kChunkFrames);
    if (got < 0) fail("{}: cannot decode audio: {}", name, sf_strerror(sndfile.get()));
    total += got;
    if (total > max_frames) too_long(total);
    const float inverse_channels = 1.0f / static_cast<float>(channels);
    for (sf_count_t frame = 0; frame < got; ++frame) {
      const float* in = interleaved.data() + static_cast<std::size_t>(frame) * channels;
      float sum = 0.0f;
      for (std::size_t c = 0; c < channels; ++c) sum += finite_or_zero(in[c]);
      mono[static_cast<std::size_t>(frame)] = sum * inverse_channels;
    }
    const bool last = got < kChunkFrames;
    if (convert)
      resampler->process(mono.data(), static_cast<std::size_t>(got), last, result.samples);
    else
      result.samples.insert(result.samples.end(), mono.begin(), mono.begin() + got);
    if (last) break;
  }
  // A decoder that stops early without an error code (a truncated file) keeps what it decoded;
  // a real decode error surfaces here.
  if (int error = sf_error(sndfile.get()); error != SF_ERR_NO_ERROR)
    fail("{}: cannot decode audio: {}", name, sf_error_number(error));
  if (total == 0) fail("{}: audio file contains no audio frames", name);
  if (length_known && total < info.frames)
    log::warn("{}: audio is truncated: header promises {} frames, {} decoded", name, info.frames,
              total);
  else if (header_disagrees_with_length(sndfile.get()))
    log::warn("{}: file is shorter than its header says (truncated?); loaded the {:.3f} s present",
              name, static_cast<double>(total) / info.samplerate);

  if (convert)
    fit_length(result.samples,
               expected_output_length(static_cast<std::size_t>(total), resampler->ratio()));
  // The sinc filter can overshoot and its output is not guaranteed finite for pathological input.
  for (float& sample : result.samples) sample = finite_or_zero(sample);
  return result;
}

AudioBuffer resample(const AudioBuffer& audio, int target_rate) {
  if (audio.sample_rate <= 0)
    fail("resample: input sample rate {} Hz must be positive", audio.sample_rate);
  if (target_rate <= 0) fail("resample: target sample rate {} Hz must be positive", target_rate);
  if (audio.sample_rate == target_rate) return audio;

  AudioBuffer result;
  result.sample_rate = target_rate;
  StreamResampler resampler(audio.sample_rate, target_rate, "resample");
  if (audio.samples.empty()) return result;
  const std::size_t length = expected_output_length(audio.samples.size(), resampler.ratio());
  result.samples.reserve(length + 1024);
  // Non-finite input would poison the whole filter state, so clean it chunk by chunk.
  std::vector<float> chunk;
  const std::size_t chunk_size = static_cast<std::size_t>(kChunkFrames);
  for (std::size_t begin = 0; begin < audio.samples.size(); begin += chunk_size) {
    const std::size_t end = std::min(audio.samples.size(), begin + chunk_size);
    chunk.assign(audio.samples.begin() + static_cast<std::ptrdiff_t>(begin),
                 audio.samples.begin() + static_cast<std::ptrdiff_t>(end));
    for (float& sample : chunk) sample = finite_or_zero(sample);
    resampler.process(chunk.data(), chunk.size(), end == audio.samples.size(), result.samples);
  }
  fit_length(result.samples, length);
  return result;
}

void write_wav(const fs::path& file, const AudioBuffer& audio) {
  const std::string name = file.string();
  if (audio.sample_rate <= 0)
    fail("{}: cannot write WAV: sample rate {} Hz must be positive", name, audio.sample_rate);

  AtomicOutput out(file);
  SF_INFO info{};
  info.samplerate = audio.sample_rate;
  info.channels = 1;
  info.format = SF_FORMAT_WAV | SF_FORMAT_PCM_16;
  {
    SndfileHandle sndfile(sf_open(out.temp_path().string().c_str(), SFM_WRITE, &info));
    if (!sndfile) fail("{}: cannot open for writing: {}", name, sf_strerror(nullptr));
    std::vector<float> chunk;
    const std::size_t chunk_size = static_cast<std::size_t>(kChunkFrames);
    for (std::size_t begin = 0; begin < audio.samples.size(); begin += chunk_size) {
      const std::size_t end = std::min(audio.samples.size(), begin + chunk_size);
      chunk.resize(end - begin);
      for (std::size_t i = begin; i < end; ++i)
        chunk[i - begin] = std::clamp(finite_or_zero(audio.samples[i]), -1.0f, 1.0f);
      const auto count = static_cast<sf_count_t>(chunk.size());
      if (sf_writef_float(sndfile.get(), chunk.data(), count) != count)
        fail("{}: write failed: {}", name, sf_strerror(sndfile.get()));
    }
    if (sf_close(sndfile.release()) != 0) fail("{}: write failed while closing", name);
  }
  out.commit();
}

}  // namespace orate::audio
