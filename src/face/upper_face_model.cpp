#include "orate/face/upper_face_model.hpp"

#include <algorithm>
#include <cmath>
#include <cstring>

#include "face_random.hpp"
#include "orate/core/error.hpp"
#include "orate/core/file.hpp"
#include "pitch.hpp"
#include "transformer.hpp"

namespace orate::face {

namespace {

constexpr char kMagic[8] = {'O', 'R', 'U', 'P', 'F', 'M', 'D', 'L'};
constexpr std::size_t kMaxModelBytes = 64u * 1024 * 1024;
constexpr const char* kKind = "upper-face model";
constexpr std::uint64_t kSalt = 0x5550464du;  // "UPFM"

// Pitch input: semitones above the speaker's median, clipped to an octave either way.
constexpr double kMaxSemitones = 12.0;
// Accent envelope: a Gaussian of this standard deviation around each accent, times its strength.
constexpr double kAccentSpreadSeconds = 0.05;
// The seeded initial history: the mean pose plus this many of its standard deviations x N(0, 1).
constexpr double kInitialSpread = 0.5;

using detail::Matrix;

void check_range(const std::string& source, const char* field, double value, double lo, double hi) {
  detail::check_field(source, kKind, field, value, lo, hi);
}

void check_statistics(const std::string& source, const char* what, const std::vector<float>& mean,
                      const std::vector<float>& spread, std::size_t size, bool spread_positive) {
  if (mean.size() != size || spread.size() != size)
    fail("{}: upper-face model {} have {} and {} values (need {})", source, what, mean.size(),
         spread.size(), size);
  for (std::size_t i = 0; i < size; ++i)
    if (!std::isfinite(mean[i]) || !std::isfinite(spread[i]) ||
        !(spread_positive ? spread[i] > 0.0f : spread[i] >= 0.0f))
      fail("{}: upper-face model {} value {} is not valid (mean {}, spread {})", source, what, i,
           mean[i], spread[i]);
}

}  // namespace

const Tensor& UpperFaceModelWeights::tensor(const std::string& name) const {
  for (const auto& t : tensors)
    if (t.name == name) return t;
  fail("upper-face model weights have no tensor '{}'", name);
}

std::vector<Tensor> upper_face_model_tensor_shapes(const UpperFaceModelConfig& c) {
  std::vector<Tensor> out;
  auto add = [&out](std::string name, std::vector<int> shape) {
    out.push_back({std::move(name), std::move(shape), {}});
  };
  const int d = c.model_dim, channels = static_cast<int>(c.outputs.size());
  add("audio_input.weight", {d, c.audio_dim()});
  add("audio_input.bias", {d});
  for (int l = 0; l < c.encoder_layers; ++l)
    detail::add_banded_block_shapes(out, "encoder." + std::to_string(l) + ".", d, c.heads,
                                    c.encoder_past, c.encoder_future, c.ffn_dim);
  add("encoder_norm.weight", {d});
  add("encoder_norm.bias", {d});
  add("history_input.weight", {d, channels});
  add("history_input.bias", {d});
  add("history_position", {c.history_frames, d});
  add("history_norm.weight", {d});
  add("history_norm.bias", {d});
  add("query_embedding", {c.chunk_frames, d});
  for (int l = 0; l < c.decoder_layers; ++l) {
    auto p = "decoder." + std::to_string(l) + ".";
    for (const char* attention : {"self_attention", "cross_attention"}) {
      auto norm = std::string(attention) == "self_attention" ? "norm1" : "norm2";
      add(p + norm + ".weight", {d});
      add(p + norm + ".bias", {d});
      add(p + attention + ".in_proj.weight", {3 * d, d});
      add(p + attention + ".in_proj.bias", {3 * d});
      add(p + attention + ".out_proj.weight", {d, d});
      add(p + attention + ".out_proj.bias", {d});
    }
    add(p + "cross_attention.position_bias", {c.heads, c.cross_past + c.cross_future + 1});
    add(p + "norm3.weight", {d});
    add(p + "norm3.bias", {d});
    add(p + "ffn.linear1.weight", {c.ffn_dim, d});
    add(p + "ffn.linear1.bias", {c.ffn_dim});
    add(p + "ffn.linear2.weight", {d, c.ffn_dim});
    add(p + "ffn.linear2.bias", {d});
  }
  add("final_norm.weight", {d});
  add("final_norm.bias", {d});
  add("output.weight", {channels, d});
  add("output.bias", {channels});
  return out;
}

void check_upper_face_model(const UpperFaceModelWeights& w, const std::string& source) {
  const auto& c = w.config;
  detail::check_audio_config(c, source, kKind);
  detail::check_network_width(c, source, kKind);
  check_range(source, "encoder_layers", c.encoder_layers, 0, 16);
  check_range(source, "encoder_past", c.encoder_past, 0, 1000);
  check_range(source, "encoder_future", c.encoder_future, 0, 1000);
  check_range(source, "decoder_layers", c.decoder_layers, 1, 16);
  check_range(source, "history_frames", c.history_frames, 1, 1000);
  check_range(source, "chunk_frames", c.chunk_frames, 1, 1000);
  check_range(source, "cross_past", c.cross_past, c.chunk_frames - 1, 1000);
  check_range(source, "cross_future", c.cross_future, 0, 1000);
  check_range(source, "history_noise", c.history_noise, 0, 1);
  if (c.outputs.empty()) fail("{}: upper-face model predicts no channels", source);
  const auto channels = upper_face_channels();
  for (auto shape : c.outputs)
    if (std::find(channels.begin(), channels.end(), shape) == channels.end())
      fail("{}: upper-face model output '{}' is not an upper-face channel", source, name(shape));
  check_statistics(source, "normalisation statistics", w.audio_mean, w.audio_stddev,
                   static_cast<std::size_t>(c.audio_dim()), true);
  check_statistics(source, "pose statistics", w.pose_mean, w.pose_stddev, c.outputs.size(), false);
  detail::check_tensors(w.tensors, upper_face_model_tensor_shapes(c), source, kKind);
}

std::string serialize_upper_face_model(const UpperFaceModelWeights& w) {
  check_upper_face_model(w, "upper-face model");
  detail::ByteWriter body;
  const auto& c = w.config;
  detail::write_audio_config(body, c);
  for (int v : {c.model_dim, c.heads, c.ffn_dim, c.encoder_layers, c.encoder_past, c.encoder_future,
                c.decoder_layers, c.history_frames, c.chunk_frames, c.cross_past, c.cross_future})
    body.put(static_cast<std::int32_t>(v));
  body.put(c.history_noise);
  detail::write_outputs(body, c.outputs);
  body.put_string(c.description);
  body.put_floats(w.audio_mean);
  body.put_floats(w.audio_stddev);
  body.put_floats(w.pose_mean);
  body.put_floats(w.pose_stddev);
  detail::write_tensors(body, w.tensors);
  detail::write_end_tag(body);
  return detail::frame_weights_file(kMagic, kUpperFaceModelFormatVersion, std::move(body.bytes()));
}

UpperFaceModelWeights parse_upper_face_model(const std::string& bytes, const std::string& source) {
  auto in = detail::open_weights_file(bytes, source, kMagic, kUpperFaceModelFormatVersion, kKind,
                                      "orate train upper-face");
  UpperFaceModelWeights w;
  auto& c = w.config;
  detail::read_audio_config(in, c);
  for (int* v :
       {&c.model_dim, &c.heads, &c.ffn_dim, &c.encoder_layers, &c.encoder_past, &c.encoder_future,
        &c.decoder_layers, &c.history_frames, &c.chunk_frames, &c.cross_past, &c.cross_future})
    *v = in.get<std::int32_t>("the config");
  c.history_noise = in.get<float>("the config");
  c.outputs = detail::read_outputs(in, source, kKind);
  c.description = in.get_string("the description");
  w.audio_mean = in.get_floats("the normalisation statistics");
  w.audio_stddev = in.get_floats("the normalisation statistics");
  w.pose_mean = in.get_floats("the pose statistics");
  w.pose_stddev = in.get_floats("the pose statistics");
  w.tensors = detail::read_tensors(in, source, kKind);
  detail::read_end_tag(in);
  check_upper_face_model(w, source);
  return w;
}

void write_upper_face_model(const std::filesystem::path& file, const UpperFaceModelWeights& w) {
  write_text_file(file, serialize_upper_face_model(w));
}

UpperFaceModelWeights read_upper_face_model(const std::filesystem::path& file) {
  return parse_upper_face_model(read_text_file(file, kMaxModelBytes), file.string());
}

audio::FeatureOptions upper_face_feature_options(const UpperFaceModelConfig& c) {
  return detail::audio_feature_options(c);
}

UpperFaceInputs make_upper_face_inputs(const audio::Features& features) {
  UpperFaceInputs in;
  in.frame_count = features.frame_count;
  const int dim = features.n_mfcc + features.n_mels + kUpperFaceProsodyInputs;
  in.audio.resize(static_cast<std::size_t>(in.frame_count) * dim);
  const auto pitch = detail::semitones(features);
  const int reach = static_cast<int>(std::ceil(3.0 * kAccentSpreadSeconds * features.fps));
  std::vector<float> accent(static_cast<std::size_t>(in.frame_count), 0.0f);
  for (const auto& a : features.accents) {
    const int centre = static_cast<int>(std::lround((a.time - features.start_time) * features.fps));
    for (int i = std::max(0, centre - reach); i <= std::min(in.frame_count - 1, centre + reach);
         ++i) {
      const double z = (features.frame_time(i) - a.time) / kAccentSpreadSeconds;
      accent[static_cast<std::size_t>(i)] =
          std::max(accent[static_cast<std::size_t>(i)],
                   static_cast<float>(a.strength * std::exp(-0.5 * z * z)));
    }
  }
  for (int i = 0; i < in.frame_count; ++i) {
    auto* row = in.audio.data() + static_cast<std::size_t>(i) * dim;
    auto mfcc = features.mfcc_frame(i);
    auto mel = features.log_mel_frame(i);
    row = std::copy(mfcc.begin(), mfcc.end(), row);
    row = std::copy(mel.begin(), mel.end(), row);
    const double st = pitch[static_cast<std::size_t>(i)];
    row[0] =
        std::isnan(st) ? 0.0f : static_cast<float>(std::clamp(st, -kMaxSemitones, kMaxSemitones));
    row[1] = features.voicing[static_cast<std::size_t>(i)];
    row[2] = accent[static_cast<std::size_t>(i)];
  }
  return in;
}

UpperFaceNoise upper_face_noise(const UpperFaceModelWeights& w, int frame_count,
                                std::uint64_t seed) {
  const auto& c = w.config;
  const auto channels = c.outputs.size();
  detail::Random random(seed, kSalt);
  UpperFaceNoise noise;
  std::vector<float> start(channels);
  for (std::size_t k = 0; k < channels; ++k)
    start[k] = static_cast<float>(
        std::clamp(w.pose_mean[k] + kInitialSpread * w.pose_stddev[k] * random.normal(), 0.0, 1.0));
  for (int h = 0; h < c.history_frames; ++h)
    noise.initial_history.insert(noise.initial_history.end(), start.begin(), start.end());
  noise.history_noise.resize(static_cast<std::size_t>(std::max(frame_count, 0)) * channels);
  for (auto& v : noise.history_noise) v = static_cast<float>(c.history_noise * random.normal());
  return noise;
}

LearnedUpperFace::LearnedUpperFace(UpperFaceModelWeights weights) : weights_(std::move(weights)) {
  check_upper_face_model(weights_, "upper-face model");
}

LearnedUpperFace LearnedUpperFace::load(const std::filesystem::path& file) {
  return LearnedUpperFace(read_upper_face_model(file));
}

std::vector<float> LearnedUpperFace::run(const UpperFaceInputs& inputs,
                                         const UpperFaceNoise& noise) const {
  const auto& c = weights_.config;
  const int frames = inputs.frame_count, a_dim = c.audio_dim(), d = c.model_dim;
  const int channels = static_cast<int>(c.outputs.size()), H = c.history_frames, K = c.chunk_frames;
  if (inputs.audio.size() != static_cast<std::size_t>(frames) * a_dim)
    fail("upper-face model: inputs of {} frames have {} audio values (model reads {} per frame)",
         frames, inputs.audio.size(), a_dim);
  if (noise.initial_history.size() != static_cast<std::size_t>(H) * channels ||
      noise.history_noise.size() != static_cast<std::size_t>(frames) * channels)
    fail("upper-face model: the rollout noise has {} history and {} frame values (need {} and {})",
         noise.initial_history.size(), noise.history_noise.size(), H * channels, frames * channels);
  if (frames == 0) return {};
  auto tensor = [this](const std::string& name) -> const Tensor& { return weights_.tensor(name); };
  auto as_matrix = [](const Tensor& t) {
    return Eigen::Map<const Matrix>(t.data.data(), t.shape[0], t.shape[1]);
  };

  // Audio encoder over the whole utterance.
  Matrix x(frames, a_dim);
  for (int i = 0; i < frames; ++i)
    for (int k = 0; k < a_dim; ++k)
      x(i, k) = (inputs.audio[static_cast<std::size_t>(i) * a_dim + k] - weights_.audio_mean[k]) /
                weights_.audio_stddev[k];
  Matrix audio = detail::linear(x, tensor("audio_input.weight"), tensor("audio_input.bias"));
  for (int l = 0; l < c.encoder_layers; ++l)
    audio = detail::banded_block(std::move(audio), tensor, "encoder." + std::to_string(l) + ".",
                                 c.heads, c.encoder_past, c.encoder_future);
  audio = detail::layer_norm(audio, tensor("encoder_norm.weight"), tensor("encoder_norm.bias"));
  // The audio's keys and values of each decoder layer's cross-attention, computed once.
  std::vector<Matrix> audio_keys, audio_values;
  for (int l = 0; l < c.decoder_layers; ++l) {
    auto p = "decoder." + std::to_string(l) + ".cross_attention.in_proj.";
    audio_keys.push_back(
        detail::linear_rows(audio, tensor(p + "weight"), tensor(p + "bias"), d, d));
    audio_values.push_back(
        detail::linear_rows(audio, tensor(p + "weight"), tensor(p + "bias"), 2 * d, d));
  }

  // The motion sequence: the initial history, then each predicted frame (plus its noise).
  Matrix motion(H + frames, channels);
  for (int h = 0; h < H; ++h)
    for (int k = 0; k < channels; ++k)
      motion(h, k) = noise.initial_history[static_cast<std::size_t>(h * channels + k)];
  std::vector<float> out(static_cast<std::size_t>(frames) * channels);
  std::vector<int> query_frames(static_cast<std::size_t>(K));
  const auto queries = as_matrix(tensor("query_embedding"));
  const auto position = as_matrix(tensor("history_position"));
  for (int t = 0; t < frames; t += K) {
    Matrix memory = detail::linear(motion.middleRows(t, H), tensor("history_input.weight"),
                                   tensor("history_input.bias")) +
                    position;
    memory = detail::layer_norm(memory, tensor("history_norm.weight"), tensor("history_norm.bias"));
    for (int k = 0; k < K; ++k) query_frames[static_cast<std::size_t>(k)] = t + k;
    Matrix q = queries;
    for (int l = 0; l < c.decoder_layers; ++l) {
      auto p = "decoder." + std::to_string(l) + ".";
      auto& self_w = tensor(p + "self_attention.in_proj.weight");
      auto& self_b = tensor(p + "self_attention.in_proj.bias");
      Matrix y = detail::layer_norm(q, tensor(p + "norm1.weight"), tensor(p + "norm1.bias"));
      Matrix context(H + K, d);
      context << memory, y;
      Matrix attended = detail::attend(detail::linear_rows(y, self_w, self_b, 0, d),
                                       detail::linear_rows(context, self_w, self_b, d, d),
                                       detail::linear_rows(context, self_w, self_b, 2 * d, d),
                                       c.heads, nullptr, 0, 0);
      q += detail::linear(attended, tensor(p + "self_attention.out_proj.weight"),
                          tensor(p + "self_attention.out_proj.bias"));
      y = detail::layer_norm(q, tensor(p + "norm2.weight"), tensor(p + "norm2.bias"));
      attended = detail::attend(
          detail::linear_rows(y, tensor(p + "cross_attention.in_proj.weight"),
                              tensor(p + "cross_attention.in_proj.bias"), 0, d),
          audio_keys[static_cast<std::size_t>(l)], audio_values[static_cast<std::size_t>(l)],
          c.heads, &tensor(p + "cross_attention.position_bias"), c.cross_past, c.cross_future,
          query_frames);
      q += detail::linear(attended, tensor(p + "cross_attention.out_proj.weight"),
                          tensor(p + "cross_attention.out_proj.bias"));
      q += detail::feed_forward(q, tensor, p, "norm3");
    }
    q = detail::layer_norm(q, tensor("final_norm.weight"), tensor("final_norm.bias"));
    Matrix predicted =
        detail::sigmoid(detail::linear(q, tensor("output.weight"), tensor("output.bias")));
    for (int k = 0; k < K && t + k < frames; ++k)
      for (int ch = 0; ch < channels; ++ch) {
        const auto f = static_cast<std::size_t>(t + k);
        out[f * channels + ch] = predicted(k, ch);
        motion(H + t + k, ch) =
            std::clamp(predicted(k, ch) + noise.history_noise[f * channels + ch], 0.0f, 1.0f);
      }
  }
  return out;
}

FaceTrack LearnedUpperFace::animate(const UpperFaceInput& input) const {
  const auto& c = weights_.config;
  if (input.speech.audio.samples.empty())
    fail("upper-face model: the speech has no audio (the learned model reads the audio)");
  auto features = audio::extract_features(input.speech.audio, upper_face_feature_options(c));
  auto inputs = make_upper_face_inputs(features);
  auto predicted = run(inputs, upper_face_noise(weights_, inputs.frame_count, input.seed));
  const std::size_t channels = c.outputs.size();
  auto track = FaceTrack::neutral(c.fps, features.frame_count, false, features.start_time);
  for (int i = 0; i < track.frame_count; ++i)
    for (std::size_t k = 0; k < channels; ++k)
      track.set(i, c.outputs[k], predicted[static_cast<std::size_t>(i) * channels + k]);
  const auto& grid = input.grid;
  auto out = FaceTrack::neutral(grid.fps, grid.frame_count, false, grid.start_time);
  for (int i = 0; i < out.frame_count; ++i)
    for (auto shape : c.outputs) out.set(i, shape, track.sample(shape, out.frame_time(i)));
  return out;
}

double upper_face_ssim(std::span<const float> predicted, std::span<const float> target) {
  if (predicted.size() != target.size() || predicted.empty())
    fail("upper-face SSIM: images of {} and {} values", predicted.size(), target.size());
  const auto n = static_cast<double>(predicted.size());
  double mp = 0, mt = 0;
  for (std::size_t i = 0; i < predicted.size(); ++i) mp += predicted[i], mt += target[i];
  mp /= n, mt /= n;
  double vp = 0, vt = 0, cov = 0;
  for (std::size_t i = 0; i < predicted.size(); ++i) {
    const double a = predicted[i] - mp, b = target[i] - mt;
    vp += a * a, vt += b * b, cov += a * b;
  }
  vp /= n, vt /= n, cov /= n;
  return (2 * mp * mt + kSsimC1) * (2 * cov + kSsimC2) /
         ((mp * mp + mt * mt + kSsimC1) * (vp + vt + kSsimC2));
}

double mean_window_ssim(std::span<const float> predicted, std::span<const float> target,
                        int channels, int window, int stride) {
  if (channels < 1 || window < 1 || stride < 1 || predicted.size() != target.size() ||
      predicted.size() % static_cast<std::size_t>(channels) != 0 || predicted.empty())
    fail("upper-face SSIM: {} and {} values of {} channels, window {}, stride {}", predicted.size(),
         target.size(), channels, window, stride);
  const int frames = static_cast<int>(predicted.size() / static_cast<std::size_t>(channels));
  const int w = std::min(window, frames);
  double total = 0;
  int count = 0;
  for (int s = 0;; s += stride) {
    const int start = std::min(s, frames - w);
    const auto offset = static_cast<std::size_t>(start) * channels,
               size = static_cast<std::size_t>(w) * channels;
    total += upper_face_ssim(predicted.subspan(offset, size), target.subspan(offset, size));
    ++count;
    if (start + w >= frames) break;
  }
  return total / count;
}

}  // namespace orate::face
