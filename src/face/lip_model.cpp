#include "orate/face/lip_model.hpp"

#include <algorithm>
#include <cmath>
#include <cstring>

#include "orate/core/error.hpp"
#include "orate/core/file.hpp"
#include "orate/speech/phonemes.hpp"
#include "transformer.hpp"

namespace orate::face {

namespace {

constexpr char kMagic[8] = {'O', 'R', 'L', 'I', 'P', 'M', 'D', 'L'};
constexpr std::size_t kMaxModelBytes = 256u * 1024 * 1024;
constexpr const char* kKind = "lip model";

using detail::Matrix;

void check_range(const std::string& source, const char* field, double value, double lo, double hi) {
  detail::check_field(source, kKind, field, value, lo, hi);
}

}  // namespace

std::vector<BlendShape> lip_model_default_outputs() {
  std::vector<BlendShape> out;
  for (int k = index(BlendShape::jawForward); k <= index(BlendShape::mouthUpperUpRight); ++k)
    out.push_back(static_cast<BlendShape>(k));
  return out;
}

int lip_model_phoneme_count() {
  return 1 + static_cast<int>(speech::phoneme_inventory().size());
}

int lip_model_phoneme_id(std::string_view symbol) {
  auto inventory = speech::phoneme_inventory();
  for (std::size_t i = 0; i < inventory.size(); ++i)
    if (inventory[i].symbol == symbol) return 1 + static_cast<int>(i);
  return 0;
}

const Tensor& LipModelWeights::tensor(const std::string& name) const {
  for (const auto& t : tensors)
    if (t.name == name) return t;
  fail("lip model weights have no tensor '{}'", name);
}

std::vector<Tensor> lip_model_tensor_shapes(const LipModelConfig& c) {
  std::vector<Tensor> out;
  auto add = [&out](std::string name, std::vector<int> shape) {
    out.push_back({std::move(name), std::move(shape), {}});
  };
  const int d = c.model_dim;
  add("phoneme_embedding.weight", {lip_model_phoneme_count(), c.phoneme_dim});
  add("input.weight", {d, c.audio_dim() + c.phoneme_dim});
  add("input.bias", {d});
  for (int l = 0; l < c.layers; ++l)
    detail::add_banded_block_shapes(out, "layers." + std::to_string(l) + ".", d, c.heads,
                                    c.past_frames, c.future_frames, c.ffn_dim);
  add("final_norm.weight", {d});
  add("final_norm.bias", {d});
  add("output.weight", {static_cast<int>(c.outputs.size()), d});
  add("output.bias", {static_cast<int>(c.outputs.size())});
  return out;
}

void check_lip_model(const LipModelWeights& w, const std::string& source) {
  const auto& c = w.config;
  detail::check_audio_config(c, source, kKind);
  detail::check_network_width(c, source, kKind);
  check_range(source, "layers", c.layers, 1, 16);
  check_range(source, "phoneme_dim", c.phoneme_dim, 1, 256);
  check_range(source, "past_frames", c.past_frames, 0, 1000);
  check_range(source, "future_frames", c.future_frames, 0, 1000);
  if (c.outputs.empty()) fail("{}: lip model predicts no channels", source);
  if (w.audio_mean.size() != static_cast<std::size_t>(c.audio_dim()) ||
      w.audio_stddev.size() != w.audio_mean.size())
    fail("{}: lip model normalisation statistics have {} and {} values (need {})", source,
         w.audio_mean.size(), w.audio_stddev.size(), c.audio_dim());
  for (float s : w.audio_stddev)
    if (!(s > 0.0f) || !std::isfinite(s))
      fail("{}: lip model normalisation standard deviation {} is not positive", source, s);
  detail::check_tensors(w.tensors, lip_model_tensor_shapes(c), source, kKind);
}

std::string serialize_lip_model(const LipModelWeights& w) {
  check_lip_model(w, "lip model");
  detail::ByteWriter body;
  const auto& c = w.config;
  detail::write_audio_config(body, c);
  for (int v :
       {c.model_dim, c.heads, c.layers, c.ffn_dim, c.phoneme_dim, c.past_frames, c.future_frames})
    body.put(static_cast<std::int32_t>(v));
  detail::write_outputs(body, c.outputs);
  body.put_string(c.description);
  body.put_floats(w.audio_mean);
  body.put_floats(w.audio_stddev);
  detail::write_tensors(body, w.tensors);
  detail::write_end_tag(body);
  return detail::frame_weights_file(kMagic, kLipModelFormatVersion, std::move(body.bytes()));
}

LipModelWeights parse_lip_model(const std::string& bytes, const std::string& source) {
  auto in = detail::open_weights_file(bytes, source, kMagic, kLipModelFormatVersion, kKind,
                                      "orate train face");
  LipModelWeights w;
  auto& c = w.config;
  detail::read_audio_config(in, c);
  for (int* v : {&c.model_dim, &c.heads, &c.layers, &c.ffn_dim, &c.phoneme_dim, &c.past_frames,
                 &c.future_frames})
    *v = in.get<std::int32_t>("the config");
  c.outputs = detail::read_outputs(in, source, kKind);
  c.description = in.get_string("the description");
  w.audio_mean = in.get_floats("the normalisation statistics");
  w.audio_stddev = in.get_floats("the normalisation statistics");
  w.tensors = detail::read_tensors(in, source, kKind);
  detail::read_end_tag(in);
  check_lip_model(w, source);
  return w;
}

void write_lip_model(const std::filesystem::path& file, const LipModelWeights& weights) {
  write_text_file(file, serialize_lip_model(weights));
}

LipModelWeights read_lip_model(const std::filesystem::path& file) {
  return parse_lip_model(read_text_file(file, kMaxModelBytes), file.string());
}

audio::FeatureOptions lip_feature_options(const LipModelConfig& c) {
  return detail::audio_feature_options(c);
}

LipInputs make_lip_inputs(const audio::Features& features, const speech::SpeechTrack* speech) {
  LipInputs in;
  in.frame_count = features.frame_count;
  const int dim = features.n_mfcc + features.n_mels;
  in.audio.resize(static_cast<std::size_t>(in.frame_count) * dim);
  in.phonemes.assign(static_cast<std::size_t>(in.frame_count), 0);
  for (int i = 0; i < in.frame_count; ++i) {
    auto* row = in.audio.data() + static_cast<std::size_t>(i) * dim;
    auto mfcc = features.mfcc_frame(i);
    auto mel = features.log_mel_frame(i);
    std::copy(mfcc.begin(), mfcc.end(), row);
    std::copy(mel.begin(), mel.end(), row + features.n_mfcc);
    if (speech) {
      long p = find_at(speech->phonemes, features.frame_time(i));
      if (p >= 0)
        in.phonemes[static_cast<std::size_t>(i)] =
            lip_model_phoneme_id(speech->phonemes[static_cast<std::size_t>(p)].value.symbol);
    }
  }
  return in;
}

LipModel::LipModel(LipModelWeights weights) : weights_(std::move(weights)) {
  check_lip_model(weights_, "lip model");
}

LipModel LipModel::load(const std::filesystem::path& file) {
  return LipModel(read_lip_model(file));
}

std::vector<float> LipModel::run(const LipInputs& inputs) const {
  const auto& c = weights_.config;
  const int frames = inputs.frame_count;
  const int audio_dim = c.audio_dim();
  if (inputs.audio.size() != static_cast<std::size_t>(frames) * audio_dim ||
      inputs.phonemes.size() != static_cast<std::size_t>(frames))
    fail(
        "lip model: inputs of {} frames have {} audio values and {} phonemes (model reads {} "
        "audio values per frame)",
        frames, inputs.audio.size(), inputs.phonemes.size(), audio_dim);
  if (frames == 0) return {};
  const auto& embedding = weights_.tensor("phoneme_embedding.weight");
  Matrix x(frames, audio_dim + c.phoneme_dim);
  for (int i = 0; i < frames; ++i) {
    for (int k = 0; k < audio_dim; ++k)
      x(i, k) =
          (inputs.audio[static_cast<std::size_t>(i) * audio_dim + k] - weights_.audio_mean[k]) /
          weights_.audio_stddev[k];
    int id = inputs.phonemes[static_cast<std::size_t>(i)];
    if (id < 0 || id >= lip_model_phoneme_count())
      fail("lip model: phoneme id {} out of range", id);
    for (int k = 0; k < c.phoneme_dim; ++k)
      x(i, audio_dim + k) = embedding.data[static_cast<std::size_t>(id) * c.phoneme_dim + k];
  }
  auto tensor = [this](const std::string& name) -> const Tensor& { return weights_.tensor(name); };
  Matrix h = detail::linear(x, tensor("input.weight"), tensor("input.bias"));
  for (int l = 0; l < c.layers; ++l)
    h = detail::banded_block(std::move(h), tensor, "layers." + std::to_string(l) + ".", c.heads,
                             c.past_frames, c.future_frames);
  h = detail::layer_norm(h, tensor("final_norm.weight"), tensor("final_norm.bias"));
  Matrix out = detail::sigmoid(detail::linear(h, tensor("output.weight"), tensor("output.bias")));
  return {out.data(), out.data() + out.size()};
}

FaceTrack LipModel::animate(const speech::SpeechTrack& speech,
                            const LipModelOptions& options) const {
  const auto& c = weights_.config;
  if (options.fps != 0.0) check_range("lip model options", "fps", options.fps, 1e-9, 1000);
  if (speech.audio.samples.empty())
    fail(
        "lip model: the speech has no audio (the learned model reads the audio; use the "
        "coarticulation model for phonemes alone)");
  auto features = audio::extract_features(speech.audio, lip_feature_options(c));
  bool has_words = false;
  for (const auto& p : speech.phonemes) has_words |= p.value.word >= 0;
  auto inputs = make_lip_inputs(features, options.use_phonemes && has_words ? &speech : nullptr);
  auto predicted = run(inputs);
  const std::size_t channels = c.outputs.size();
  auto track = FaceTrack::neutral(c.fps, features.frame_count, false, features.start_time);
  for (int i = 0; i < track.frame_count; ++i)
    for (std::size_t k = 0; k < channels; ++k)
      track.set(i, c.outputs[k], predicted[static_cast<std::size_t>(i) * channels + k]);
  if (options.fps == 0.0 || std::abs(options.fps - c.fps) < 1e-9) return track;
  auto frames = static_cast<int>(std::floor(track.duration() * options.fps + 1e-9));
  auto resampled = FaceTrack::neutral(options.fps, frames, false, track.start_time);
  for (int i = 0; i < frames; ++i)
    for (auto shape : c.outputs)
      resampled.set(i, shape, track.sample(shape, resampled.frame_time(i)));
  return resampled;
}

}  // namespace orate::face
