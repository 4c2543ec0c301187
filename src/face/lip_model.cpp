#include "orate/face/lip_model.hpp"

#include <Eigen/Core>
#include <algorithm>
#include <bit>
#include <cmath>
#include <cstring>

#include "orate/core/error.hpp"
#include "orate/core/file.hpp"
#include "orate/speech/phonemes.hpp"

namespace orate::face {

namespace {

constexpr char kMagic[8] = {'O', 'R', 'L', 'I', 'P', 'M', 'D', 'L'};
constexpr char kEndTag[4] = {'E', 'N', 'D', '!'};
constexpr std::size_t kMaxModelBytes = 256u * 1024 * 1024;
constexpr float kLayerNormEpsilon = 1e-5f;

static_assert(std::endian::native == std::endian::little, "the weights format is little-endian");

using Matrix = Eigen::Matrix<float, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>;
using ConstMap = Eigen::Map<const Matrix>;
using ConstVector = Eigen::Map<const Eigen::RowVectorXf>;

class Writer {
 public:
  template <typename T>
  void put(T value) {
    char bytes[sizeof(T)];
    std::memcpy(bytes, &value, sizeof(T));
    out_.append(bytes, sizeof(T));
  }
  void put_string(const std::string& s) {
    put(static_cast<std::uint32_t>(s.size()));
    out_ += s;
  }
  void put_floats(const std::vector<float>& values) {
    put(static_cast<std::uint32_t>(values.size()));
    out_.append(reinterpret_cast<const char*>(values.data()), values.size() * sizeof(float));
  }
  void put_raw(const char* data, std::size_t n) { out_.append(data, n); }
  std::string& bytes() { return out_; }

 private:
  std::string out_;
};

class Reader {
 public:
  Reader(const std::string& bytes, const std::string& source) : bytes_(bytes), source_(source) {}
  template <typename T>
  T get(const char* what) {
    need(sizeof(T), what);
    T value;
    std::memcpy(&value, bytes_.data() + pos_, sizeof(T));
    pos_ += sizeof(T);
    return value;
  }
  std::string get_string(const char* what) {
    auto n = get<std::uint32_t>(what);
    need(n, what);
    std::string s = bytes_.substr(pos_, n);
    pos_ += n;
    return s;
  }
  std::vector<float> get_floats(const char* what) {
    auto n = get<std::uint32_t>(what);
    need(static_cast<std::size_t>(n) * sizeof(float), what);
    std::vector<float> values(n);
    std::memcpy(values.data(), bytes_.data() + pos_, n * sizeof(float));
    pos_ += n * sizeof(float);
    return values;
  }
  void expect(const char* tag, std::size_t n, const char* what) {
    need(n, what);
    if (std::memcmp(bytes_.data() + pos_, tag, n) != 0) fail("{}: {} missing", source_, what);
    pos_ += n;
  }
  std::size_t remaining() const { return bytes_.size() - pos_; }

 private:
  void need(std::size_t n, const char* what) const {
    if (bytes_.size() - pos_ < n)
      fail("{}: truncated lip model weights (file ends inside {})", source_, what);
  }
  const std::string& bytes_;
  const std::string& source_;
  std::size_t pos_ = 0;
};

void check_range(const std::string& source, const char* field, double value, double lo, double hi) {
  if (!(value >= lo && value <= hi))
    fail("{}: lip model {} is {} (must be in [{}, {}])", source, field, value, lo, hi);
}

Matrix layer_norm(const Matrix& x, const Tensor& gain, const Tensor& bias) {
  Matrix y(x.rows(), x.cols());
  ConstVector g(gain.data.data(), static_cast<Eigen::Index>(gain.data.size()));
  ConstVector b(bias.data.data(), static_cast<Eigen::Index>(bias.data.size()));
  for (Eigen::Index i = 0; i < x.rows(); ++i) {
    auto row = x.row(i);
    float mean = row.mean();
    float variance = (row.array() - mean).square().mean();
    y.row(i) = ((row.array() - mean) / std::sqrt(variance + kLayerNormEpsilon)).matrix();
    y.row(i) = (y.row(i).array() * g.array() + b.array()).matrix();
  }
  return y;
}

ConstMap as_matrix(const Tensor& t) {
  return ConstMap(t.data.data(), t.shape[0], t.shape[1]);
}

// y = x Wᵀ + b, W [out, in].
Matrix linear(const Matrix& x, const Tensor& weight, const Tensor& bias) {
  Matrix y = x * as_matrix(weight).transpose();
  y.rowwise() += ConstVector(bias.data.data(), static_cast<Eigen::Index>(bias.data.size()));
  return y;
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
  for (int l = 0; l < c.layers; ++l) {
    auto p = "layers." + std::to_string(l) + ".";
    add(p + "norm1.weight", {d});
    add(p + "norm1.bias", {d});
    add(p + "attention.in_proj.weight", {3 * d, d});
    add(p + "attention.in_proj.bias", {3 * d});
    add(p + "attention.out_proj.weight", {d, d});
    add(p + "attention.out_proj.bias", {d});
    add(p + "attention.position_bias", {c.heads, c.past_frames + c.future_frames + 1});
    add(p + "norm2.weight", {d});
    add(p + "norm2.bias", {d});
    add(p + "ffn.linear1.weight", {c.ffn_dim, d});
    add(p + "ffn.linear1.bias", {c.ffn_dim});
    add(p + "ffn.linear2.weight", {d, c.ffn_dim});
    add(p + "ffn.linear2.bias", {d});
  }
  add("final_norm.weight", {d});
  add("final_norm.bias", {d});
  add("output.weight", {static_cast<int>(c.outputs.size()), d});
  add("output.bias", {static_cast<int>(c.outputs.size())});
  return out;
}

void check_lip_model(const LipModelWeights& w, const std::string& source) {
  const auto& c = w.config;
  check_range(source, "fps", c.fps, 1, 1000);
  check_range(source, "n_mels", c.n_mels, 8, 128);
  check_range(source, "n_mfcc", c.n_mfcc, 1, c.n_mels);
  check_range(source, "window_seconds", c.window_seconds, 0.005, 0.1);
  check_range(source, "mel_fmin", c.mel_fmin, 0, c.mel_fmax);
  check_range(source, "mel_fmax", c.mel_fmax, c.mel_fmin, 8000);
  check_range(source, "model_dim", c.model_dim, 4, 1024);
  check_range(source, "heads", c.heads, 1, 64);
  if (c.model_dim % c.heads != 0)
    fail("{}: lip model model_dim {} is not divisible by heads {}", source, c.model_dim, c.heads);
  check_range(source, "layers", c.layers, 1, 16);
  check_range(source, "ffn_dim", c.ffn_dim, 1, 8192);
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
  auto expected = lip_model_tensor_shapes(c);
  if (w.tensors.size() != expected.size())
    fail("{}: lip model has {} tensors (this configuration needs {})", source, w.tensors.size(),
         expected.size());
  for (std::size_t i = 0; i < expected.size(); ++i) {
    const auto& t = w.tensors[i];
    if (t.name != expected[i].name)
      fail("{}: lip model tensor {} is '{}' (expected '{}')", source, i, t.name, expected[i].name);
    if (t.shape != expected[i].shape)
      fail("{}: lip model tensor '{}' has the wrong shape", source, t.name);
    std::size_t n = 1;
    for (int dim : t.shape) n *= static_cast<std::size_t>(dim);
    if (t.data.size() != n)
      fail("{}: lip model tensor '{}' has {} values (shape needs {})", source, t.name,
           t.data.size(), n);
    for (float v : t.data)
      if (!std::isfinite(v))
        fail("{}: lip model tensor '{}' has a non-finite value", source, t.name);
  }
}

std::string serialize_lip_model(const LipModelWeights& w) {
  check_lip_model(w, "lip model");
  Writer body;
  const auto& c = w.config;
  body.put(c.fps);
  body.put(static_cast<std::int32_t>(c.n_mels));
  body.put(static_cast<std::int32_t>(c.n_mfcc));
  body.put(c.window_seconds);
  body.put(c.mel_fmin);
  body.put(c.mel_fmax);
  for (int v :
       {c.model_dim, c.heads, c.layers, c.ffn_dim, c.phoneme_dim, c.past_frames, c.future_frames})
    body.put(static_cast<std::int32_t>(v));
  body.put(static_cast<std::uint32_t>(c.outputs.size()));
  for (auto shape : c.outputs) body.put_string(std::string(name(shape)));
  body.put_string(c.description);
  body.put_floats(w.audio_mean);
  body.put_floats(w.audio_stddev);
  body.put(static_cast<std::uint32_t>(w.tensors.size()));
  for (const auto& t : w.tensors) {
    body.put_string(t.name);
    body.put(static_cast<std::uint32_t>(t.shape.size()));
    for (int dim : t.shape) body.put(static_cast<std::int32_t>(dim));
    body.put_floats(t.data);
  }
  body.put_raw(kEndTag, sizeof kEndTag);
  Writer file;
  file.put_raw(kMagic, sizeof kMagic);
  file.put(kLipModelFormatVersion);
  file.put(static_cast<std::uint32_t>(body.bytes().size()));
  file.bytes() += body.bytes();
  return std::move(file.bytes());
}

LipModelWeights parse_lip_model(const std::string& bytes, const std::string& source) {
  Reader in(bytes, source);
  if (bytes.size() < sizeof kMagic || std::memcmp(bytes.data(), kMagic, sizeof kMagic) != 0)
    fail("{}: not an orate lip model (no ORLIPMDL tag)", source);
  in.expect(kMagic, sizeof kMagic, "the tag");
  auto version = in.get<std::uint32_t>("the version");
  if (version != kLipModelFormatVersion)
    fail(
        "{}: lip model format version {}, this orate reads version {} (retrain or re-export it "
        "with this orate's `orate train face`)",
        source, version, kLipModelFormatVersion);
  auto size = in.get<std::uint32_t>("the size");
  if (in.remaining() < size)
    fail("{}: truncated lip model weights ({} of {} bytes)", source, in.remaining(), size);
  if (in.remaining() > size)
    fail("{}: {} unexpected bytes after the lip model weights", source, in.remaining() - size);
  LipModelWeights w;
  auto& c = w.config;
  c.fps = in.get<double>("the config");
  c.n_mels = in.get<std::int32_t>("the config");
  c.n_mfcc = in.get<std::int32_t>("the config");
  c.window_seconds = in.get<double>("the config");
  c.mel_fmin = in.get<double>("the config");
  c.mel_fmax = in.get<double>("the config");
  for (int* v : {&c.model_dim, &c.heads, &c.layers, &c.ffn_dim, &c.phoneme_dim, &c.past_frames,
                 &c.future_frames})
    *v = in.get<std::int32_t>("the config");
  auto outputs = in.get<std::uint32_t>("the output channels");
  if (outputs > kBlendShapeCount) fail("{}: lip model lists {} output channels", source, outputs);
  for (std::uint32_t i = 0; i < outputs; ++i) {
    auto channel = in.get_string("the output channels");
    auto shape = find_blend_shape(channel);
    if (!shape) fail("{}: lip model output '{}' is not an ARKit blend shape", source, channel);
    c.outputs.push_back(*shape);
  }
  c.description = in.get_string("the description");
  w.audio_mean = in.get_floats("the normalisation statistics");
  w.audio_stddev = in.get_floats("the normalisation statistics");
  auto count = in.get<std::uint32_t>("the tensor count");
  if (count > 10000) fail("{}: lip model lists {} tensors", source, count);
  for (std::uint32_t i = 0; i < count; ++i) {
    Tensor t;
    t.name = in.get_string("a tensor name");
    auto rank = in.get<std::uint32_t>("a tensor shape");
    if (rank > 4) fail("{}: lip model tensor '{}' has rank {}", source, t.name, rank);
    for (std::uint32_t r = 0; r < rank; ++r)
      t.shape.push_back(in.get<std::int32_t>("a tensor shape"));
    t.data = in.get_floats("tensor data");
    w.tensors.push_back(std::move(t));
  }
  in.expect(kEndTag, sizeof kEndTag, "the END! tag");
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
  audio::FeatureOptions options;
  options.fps = c.fps;
  options.n_mels = c.n_mels;
  options.n_mfcc = c.n_mfcc;
  options.window_seconds = c.window_seconds;
  options.mel_fmin = c.mel_fmin;
  options.mel_fmax = c.mel_fmax;
  return options;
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
  Matrix h = linear(x, weights_.tensor("input.weight"), weights_.tensor("input.bias"));
  const int d = c.model_dim, head_dim = d / c.heads, band = c.past_frames + c.future_frames + 1;
  const float scale = 1.0f / std::sqrt(static_cast<float>(head_dim));
  std::vector<float> scores(static_cast<std::size_t>(band));
  for (int l = 0; l < c.layers; ++l) {
    auto p = "layers." + std::to_string(l) + ".";
    auto t = [&](const char* n) -> const Tensor& { return weights_.tensor(p + n); };
    Matrix y = layer_norm(h, t("norm1.weight"), t("norm1.bias"));
    Matrix qkv = linear(y, t("attention.in_proj.weight"), t("attention.in_proj.bias"));
    const auto& bias = t("attention.position_bias").data;
    Matrix attended = Matrix::Zero(frames, d);
    for (int head = 0; head < c.heads; ++head) {
      const int q0 = head * head_dim, k0 = d + head * head_dim, v0 = 2 * d + head * head_dim;
      for (int i = 0; i < frames; ++i) {
        const int j0 = std::max(0, i - c.past_frames),
                  j1 = std::min(frames - 1, i + c.future_frames);
        float best = -INFINITY;
        for (int j = j0; j <= j1; ++j) {
          float s = qkv.row(i).segment(q0, head_dim).dot(qkv.row(j).segment(k0, head_dim)) * scale +
                    bias[static_cast<std::size_t>(head * band + (j - i + c.past_frames))];
          scores[static_cast<std::size_t>(j - j0)] = s;
          best = std::max(best, s);
        }
        float total = 0.0f;
        for (int j = j0; j <= j1; ++j) {
          auto& s = scores[static_cast<std::size_t>(j - j0)];
          s = std::exp(s - best);
          total += s;
        }
        auto out = attended.row(i).segment(q0, head_dim);
        for (int j = j0; j <= j1; ++j)
          out +=
              (scores[static_cast<std::size_t>(j - j0)] / total) * qkv.row(j).segment(v0, head_dim);
      }
    }
    h += linear(attended, t("attention.out_proj.weight"), t("attention.out_proj.bias"));
    y = layer_norm(h, t("norm2.weight"), t("norm2.bias"));
    Matrix hidden = linear(y, t("ffn.linear1.weight"), t("ffn.linear1.bias")).cwiseMax(0.0f);
    h += linear(hidden, t("ffn.linear2.weight"), t("ffn.linear2.bias"));
  }
  h = layer_norm(h, weights_.tensor("final_norm.weight"), weights_.tensor("final_norm.bias"));
  Matrix out = linear(h, weights_.tensor("output.weight"), weights_.tensor("output.bias"));
  out = (1.0f / (1.0f + (-out.array()).exp())).matrix();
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
