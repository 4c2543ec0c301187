// What the learned face models (lip_model.cpp, upper_face_model.cpp) share, not public: the
// little-endian byte reader and writer of their weights files, the named-tensor section of those
// files and its checks, and the Eigen pieces of their transformers (layer norm, linear, attention
// with an optional band and learned per-offset bias, the pre-norm banded self-attention block).
// The libtorch twins of the network pieces are in src/train/torch_modules.hpp; both sides must
// compute the same functions (the parity tests hold them to 1e-4).
#pragma once

#include <Eigen/Core>
#include <bit>
#include <cstdint>
#include <cstring>
#include <functional>
#include <span>
#include <string>
#include <vector>

#include "orate/audio/features.hpp"
#include "orate/core/error.hpp"
#include "orate/face/arkit.hpp"
#include "orate/face/tensor.hpp"

namespace orate::face::detail {

static_assert(std::endian::native == std::endian::little, "the weights formats are little-endian");

using Matrix = Eigen::Matrix<float, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>;

class ByteWriter {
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

// Reads `bytes` (which must outlive it); running out says "SOURCE: truncated KIND weights (file
// ends inside WHAT)", KIND being "lip model", "upper-face model", ...
class ByteReader {
 public:
  ByteReader(const std::string& bytes, const std::string& source, std::string kind)
      : bytes_(bytes), source_(source), kind_(std::move(kind)) {}
  template <typename T>
  T get(const char* what) {
    need(sizeof(T), what);
    T value;
    std::memcpy(&value, bytes_.data() + pos_, sizeof(T));
    pos_ += sizeof(T);
    return value;
  }
  std::string get_string(const char* what);
  std::vector<float> get_floats(const char* what);
  void expect(const char* tag, std::size_t n, const char* what);
  std::size_t remaining() const { return bytes_.size() - pos_; }

 private:
  void need(std::size_t n, const char* what) const;
  const std::string& bytes_;
  const std::string& source_;
  std::string kind_;
  std::size_t pos_ = 0;
};

// The file's header: MAGIC (8 bytes), u32 version, u32 size of the rest; then `body`, which must
// end with the "END!" tag (write_end_tag).
std::string frame_weights_file(const char (&magic)[8], std::uint32_t version, std::string body);
// Checks that header and returns a reader at the start of the body. Refusals, naming `source`:
// "not an orate KIND (no MAGIC tag)", "KIND format version V, this orate reads version W (retrain
// or re-export it with this orate's `COMMAND`)", truncation, bytes after the end.
ByteReader open_weights_file(const std::string& bytes, const std::string& source,
                             const char (&magic)[8], std::uint32_t version, const std::string& kind,
                             const std::string& command);
void write_end_tag(ByteWriter& out);
void read_end_tag(ByteReader& in);

// "SOURCE: KIND FIELD is VALUE (must be in [LO, HI])" unless lo <= value <= hi.
void check_field(const std::string& source, const std::string& kind, const char* field,
                 double value, double lo, double hi);

// The audio feature settings both models' configs carry under the same names (fps, n_mels,
// n_mfcc, window_seconds, mel_fmin, mel_fmax): their file section, checks and FeatureOptions.
template <typename Config>
void write_audio_config(ByteWriter& out, const Config& c) {
  out.put(c.fps);
  out.put(static_cast<std::int32_t>(c.n_mels));
  out.put(static_cast<std::int32_t>(c.n_mfcc));
  out.put(c.window_seconds);
  out.put(c.mel_fmin);
  out.put(c.mel_fmax);
}
template <typename Config>
void read_audio_config(ByteReader& in, Config& c) {
  c.fps = in.get<double>("the config");
  c.n_mels = in.get<std::int32_t>("the config");
  c.n_mfcc = in.get<std::int32_t>("the config");
  c.window_seconds = in.get<double>("the config");
  c.mel_fmin = in.get<double>("the config");
  c.mel_fmax = in.get<double>("the config");
}
template <typename Config>
void check_audio_config(const Config& c, const std::string& source, const std::string& kind) {
  check_field(source, kind, "fps", c.fps, 1, 1000);
  check_field(source, kind, "n_mels", c.n_mels, 8, 128);
  check_field(source, kind, "n_mfcc", c.n_mfcc, 1, c.n_mels);
  check_field(source, kind, "window_seconds", c.window_seconds, 0.005, 0.1);
  check_field(source, kind, "mel_fmin", c.mel_fmin, 0, c.mel_fmax);
  check_field(source, kind, "mel_fmax", c.mel_fmax, c.mel_fmin, 8000);
}
template <typename Config>
audio::FeatureOptions audio_feature_options(const Config& c) {
  audio::FeatureOptions options;
  options.fps = c.fps;
  options.n_mels = c.n_mels;
  options.n_mfcc = c.n_mfcc;
  options.window_seconds = c.window_seconds;
  options.mel_fmin = c.mel_fmin;
  options.mel_fmax = c.mel_fmax;
  return options;
}

// The transformer width both configs carry (model_dim divisible by heads, ffn_dim).
template <typename Config>
void check_network_width(const Config& c, const std::string& source, const std::string& kind) {
  check_field(source, kind, "model_dim", c.model_dim, 4, 1024);
  check_field(source, kind, "heads", c.heads, 1, 64);
  if (c.model_dim % c.heads != 0)
    fail("{}: {} model_dim {} is not divisible by heads {}", source, kind, c.model_dim, c.heads);
  check_field(source, kind, "ffn_dim", c.ffn_dim, 1, 8192);
}

// The output channels (u32 count, then their ARKit names).
void write_outputs(ByteWriter& out, const std::vector<BlendShape>& outputs);
std::vector<BlendShape> read_outputs(ByteReader& in, const std::string& source,
                                     const std::string& kind);

// The tensor section: u32 count, then per tensor its name, u32 rank, i32 dims, float32 values.
void write_tensors(ByteWriter& out, const std::vector<Tensor>& tensors);
std::vector<Tensor> read_tensors(ByteReader& in, const std::string& source,
                                 const std::string& kind);
// Every tensor named and shaped as `expected` (in order), with that many finite values.
void check_tensors(const std::vector<Tensor>& tensors, const std::vector<Tensor>& expected,
                   const std::string& source, const std::string& kind);

// Appends the shapes of one pre-norm banded self-attention block (names under `prefix`, as
// torch_modules.hpp's BandedBlock registers them).
void add_banded_block_shapes(std::vector<Tensor>& out, const std::string& prefix, int model_dim,
                             int heads, int past_frames, int future_frames, int ffn_dim);

using TensorLookup = std::function<const Tensor&(const std::string&)>;

Matrix layer_norm(const Matrix& x, const Tensor& gain, const Tensor& bias);
// y = x Wᵀ + b, W [out, in].
Matrix linear(const Matrix& x, const Tensor& weight, const Tensor& bias);
// The rows [first, first + count) of W and b (PyTorch's packed q/k/v projection).
Matrix linear_rows(const Matrix& x, const Tensor& weight, const Tensor& bias, int first, int count);

// Multi-head scaled dot-product attention of the rows of q over those of k and v (each row split
// into `heads` equal parts). With `position_bias` (a [heads, past + future + 1] tensor) query i,
// at frame query_frames[i] (i itself when query_frames is empty), sees only the keys j with
// -past <= j - frame <= future, scored with the bias at that offset; without it every key.
Matrix attend(const Matrix& q, const Matrix& k, const Matrix& v, int heads,
              const Tensor* position_bias, int past, int future,
              std::span<const int> query_frames = {});

// One pre-norm block: x + attention(norm1(x)) banded, then + ffn(norm2(x)) (ReLU).
Matrix banded_block(Matrix x, const TensorLookup& tensor, const std::string& prefix, int heads,
                    int past_frames, int future_frames);

// The pre-norm feed-forward residual branch only: ffn.linear2(relu(ffn.linear1(norm(x)))).
Matrix feed_forward(const Matrix& x, const TensorLookup& tensor, const std::string& prefix,
                    const std::string& norm);

Matrix sigmoid(const Matrix& x);

}  // namespace orate::face::detail
