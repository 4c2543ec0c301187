#include "transformer.hpp"

#include <algorithm>
#include <cmath>

namespace orate::face::detail {

namespace {

constexpr char kEndTag[4] = {'E', 'N', 'D', '!'};
constexpr float kLayerNormEpsilon = 1e-5f;
constexpr std::uint32_t kMaxTensors = 10000;
constexpr std::uint32_t kMaxRank = 4;

using ConstMap = Eigen::Map<const Matrix>;
using ConstVector = Eigen::Map<const Eigen::RowVectorXf>;

ConstVector as_vector(const Tensor& t) {
  return ConstVector(t.data.data(), static_cast<Eigen::Index>(t.data.size()));
}

}  // namespace

std::string ByteReader::get_string(const char* what) {
  auto n = get<std::uint32_t>(what);
  need(n, what);
  std::string s = bytes_.substr(pos_, n);
  pos_ += n;
  return s;
}

std::vector<float> ByteReader::get_floats(const char* what) {
  auto n = get<std::uint32_t>(what);
  need(static_cast<std::size_t>(n) * sizeof(float), what);
  std::vector<float> values(n);
  std::memcpy(values.data(), bytes_.data() + pos_, n * sizeof(float));
  pos_ += n * sizeof(float);
  return values;
}

void ByteReader::expect(const char* tag, std::size_t n, const char* what) {
  need(n, what);
  if (std::memcmp(bytes_.data() + pos_, tag, n) != 0) fail("{}: {} missing", source_, what);
  pos_ += n;
}

void ByteReader::need(std::size_t n, const char* what) const {
  if (bytes_.size() - pos_ < n)
    fail("{}: truncated {} weights (file ends inside {})", source_, kind_, what);
}

std::string frame_weights_file(const char (&magic)[8], std::uint32_t version, std::string body) {
  ByteWriter file;
  file.put_raw(magic, sizeof magic);
  file.put(version);
  file.put(static_cast<std::uint32_t>(body.size()));
  file.bytes() += body;
  return std::move(file.bytes());
}

ByteReader open_weights_file(const std::string& bytes, const std::string& source,
                             const char (&magic)[8], std::uint32_t version, const std::string& kind,
                             const std::string& command) {
  ByteReader in(bytes, source, kind);
  if (bytes.size() < sizeof magic || std::memcmp(bytes.data(), magic, sizeof magic) != 0)
    fail("{}: not an orate {} (no {} tag)", source, kind, std::string(magic, sizeof magic));
  in.expect(magic, sizeof magic, "the tag");
  auto found = in.get<std::uint32_t>("the version");
  if (found != version)
    fail(
        "{}: {} format version {}, this orate reads version {} (retrain or re-export it with this "
        "orate's `{}`)",
        source, kind, found, version, command);
  auto size = in.get<std::uint32_t>("the size");
  if (in.remaining() < size)
    fail("{}: truncated {} weights ({} of {} bytes)", source, kind, in.remaining(), size);
  if (in.remaining() > size)
    fail("{}: {} unexpected bytes after the {} weights", source, in.remaining() - size, kind);
  return in;
}

void check_field(const std::string& source, const std::string& kind, const char* field,
                 double value, double lo, double hi) {
  if (!(value >= lo && value <= hi))
    fail("{}: {} {} is {} (must be in [{}, {}])", source, kind, field, value, lo, hi);
}

void write_outputs(ByteWriter& out, const std::vector<BlendShape>& outputs) {
  out.put(static_cast<std::uint32_t>(outputs.size()));
  for (auto shape : outputs) out.put_string(std::string(name(shape)));
}

std::vector<BlendShape> read_outputs(ByteReader& in, const std::string& source,
                                     const std::string& kind) {
  auto count = in.get<std::uint32_t>("the output channels");
  if (count > kBlendShapeCount) fail("{}: {} lists {} output channels", source, kind, count);
  std::vector<BlendShape> outputs;
  for (std::uint32_t i = 0; i < count; ++i) {
    auto channel = in.get_string("the output channels");
    auto shape = find_blend_shape(channel);
    if (!shape) fail("{}: {} output '{}' is not an ARKit blend shape", source, kind, channel);
    outputs.push_back(*shape);
  }
  return outputs;
}

void write_end_tag(ByteWriter& out) {
  out.put_raw(kEndTag, sizeof kEndTag);
}

void read_end_tag(ByteReader& in) {
  in.expect(kEndTag, sizeof kEndTag, "the END! tag");
}

void write_tensors(ByteWriter& out, const std::vector<Tensor>& tensors) {
  out.put(static_cast<std::uint32_t>(tensors.size()));
  for (const auto& t : tensors) {
    out.put_string(t.name);
    out.put(static_cast<std::uint32_t>(t.shape.size()));
    for (int dim : t.shape) out.put(static_cast<std::int32_t>(dim));
    out.put_floats(t.data);
  }
}

std::vector<Tensor> read_tensors(ByteReader& in, const std::string& source,
                                 const std::string& kind) {
  auto count = in.get<std::uint32_t>("the tensor count");
  if (count > kMaxTensors) fail("{}: {} lists {} tensors", source, kind, count);
  std::vector<Tensor> tensors;
  for (std::uint32_t i = 0; i < count; ++i) {
    Tensor t;
    t.name = in.get_string("a tensor name");
    auto rank = in.get<std::uint32_t>("a tensor shape");
    if (rank > kMaxRank) fail("{}: {} tensor '{}' has rank {}", source, kind, t.name, rank);
    for (std::uint32_t r = 0; r < rank; ++r)
      t.shape.push_back(in.get<std::int32_t>("a tensor shape"));
    t.data = in.get_floats("tensor data");
    tensors.push_back(std::move(t));
  }
  return tensors;
}

void check_tensors(const std::vector<Tensor>& tensors, const std::vector<Tensor>& expected,
                   const std::string& source, const std::string& kind) {
  if (tensors.size() != expected.size())
    fail("{}: {} has {} tensors (this configuration needs {})", source, kind, tensors.size(),
         expected.size());
  for (std::size_t i = 0; i < expected.size(); ++i) {
    const auto& t = tensors[i];
    if (t.name != expected[i].name)
      fail("{}: {} tensor {} is '{}' (expected '{}')", source, kind, i, t.name, expected[i].name);
    if (t.shape != expected[i].shape)
      fail("{}: {} tensor '{}' has the wrong shape", source, kind, t.name);
    std::size_t n = 1;
    for (int dim : t.shape) n *= static_cast<std::size_t>(dim);
    if (t.data.size() != n)
      fail("{}: {} tensor '{}' has {} values (shape needs {})", source, kind, t.name, t.data.size(),
           n);
    for (float v : t.data)
      if (!std::isfinite(v))
        fail("{}: {} tensor '{}' has a non-finite value", source, kind, t.name);
  }
}

void add_banded_block_shapes(std::vector<Tensor>& out, const std::string& p, int d, int heads,
                             int past_frames, int future_frames, int ffn_dim) {
  auto add = [&out](std::string name, std::vector<int> shape) {
    out.push_back({std::move(name), std::move(shape), {}});
  };
  add(p + "norm1.weight", {d});
  add(p + "norm1.bias", {d});
  add(p + "attention.in_proj.weight", {3 * d, d});
  add(p + "attention.in_proj.bias", {3 * d});
  add(p + "attention.out_proj.weight", {d, d});
  add(p + "attention.out_proj.bias", {d});
  add(p + "attention.position_bias", {heads, past_frames + future_frames + 1});
  add(p + "norm2.weight", {d});
  add(p + "norm2.bias", {d});
  add(p + "ffn.linear1.weight", {ffn_dim, d});
  add(p + "ffn.linear1.bias", {ffn_dim});
  add(p + "ffn.linear2.weight", {d, ffn_dim});
  add(p + "ffn.linear2.bias", {d});
}

Matrix layer_norm(const Matrix& x, const Tensor& gain, const Tensor& bias) {
  Matrix y(x.rows(), x.cols());
  auto g = as_vector(gain);
  auto b = as_vector(bias);
  for (Eigen::Index i = 0; i < x.rows(); ++i) {
    auto row = x.row(i);
    float mean = row.mean();
    float variance = (row.array() - mean).square().mean();
    y.row(i) = ((row.array() - mean) / std::sqrt(variance + kLayerNormEpsilon)).matrix();
    y.row(i) = (y.row(i).array() * g.array() + b.array()).matrix();
  }
  return y;
}

Matrix linear(const Matrix& x, const Tensor& weight, const Tensor& bias) {
  Matrix y = x * ConstMap(weight.data.data(), weight.shape[0], weight.shape[1]).transpose();
  y.rowwise() += as_vector(bias);
  return y;
}

Matrix linear_rows(const Matrix& x, const Tensor& weight, const Tensor& bias, int first,
                   int count) {
  const int in = weight.shape[1];
  ConstMap w(weight.data.data() + static_cast<std::size_t>(first) * in, count, in);
  Matrix y = x * w.transpose();
  y.rowwise() += ConstVector(bias.data.data() + first, count);
  return y;
}

Matrix attend(const Matrix& q, const Matrix& k, const Matrix& v, int heads,
              const Tensor* position_bias, int past, int future, std::span<const int> frames) {
  const auto queries = static_cast<int>(q.rows()), keys = static_cast<int>(k.rows());
  const int d = static_cast<int>(q.cols()), head_dim = d / heads, band = past + future + 1;
  const float scale = 1.0f / std::sqrt(static_cast<float>(head_dim));
  Matrix attended = Matrix::Zero(queries, d);
  std::vector<float> scores(static_cast<std::size_t>(position_bias ? band : keys));
  for (int head = 0; head < heads; ++head) {
    const int h0 = head * head_dim;
    for (int i = 0; i < queries; ++i) {
      const int at = frames.empty() ? i : frames[static_cast<std::size_t>(i)];
      int j0 = 0, j1 = keys - 1;
      if (position_bias) j0 = std::max(0, at - past), j1 = std::min(keys - 1, at + future);
      if (j1 < j0) continue;  // no key inside the band: nothing to attend to
      float best = -INFINITY;
      for (int j = j0; j <= j1; ++j) {
        float s = q.row(i).segment(h0, head_dim).dot(k.row(j).segment(h0, head_dim)) * scale;
        if (position_bias)
          s += position_bias->data[static_cast<std::size_t>(head * band + (j - at + past))];
        scores[static_cast<std::size_t>(j - j0)] = s;
        best = std::max(best, s);
      }
      float total = 0.0f;
      for (int j = j0; j <= j1; ++j) {
        auto& s = scores[static_cast<std::size_t>(j - j0)];
        s = std::exp(s - best);
        total += s;
      }
      auto out = attended.row(i).segment(h0, head_dim);
      for (int j = j0; j <= j1; ++j)
        out += (scores[static_cast<std::size_t>(j - j0)] / total) * v.row(j).segment(h0, head_dim);
    }
  }
  return attended;
}

Matrix feed_forward(const Matrix& x, const TensorLookup& tensor, const std::string& p,
                    const std::string& norm) {
  Matrix y = layer_norm(x, tensor(p + norm + ".weight"), tensor(p + norm + ".bias"));
  Matrix hidden =
      linear(y, tensor(p + "ffn.linear1.weight"), tensor(p + "ffn.linear1.bias")).cwiseMax(0.0f);
  return linear(hidden, tensor(p + "ffn.linear2.weight"), tensor(p + "ffn.linear2.bias"));
}

Matrix banded_block(Matrix h, const TensorLookup& tensor, const std::string& p, int heads,
                    int past_frames, int future_frames) {
  Matrix y = layer_norm(h, tensor(p + "norm1.weight"), tensor(p + "norm1.bias"));
  Matrix qkv =
      linear(y, tensor(p + "attention.in_proj.weight"), tensor(p + "attention.in_proj.bias"));
  const auto d = h.cols();
  Matrix attended = attend(qkv.leftCols(d), qkv.middleCols(d, d), qkv.rightCols(d), heads,
                           &tensor(p + "attention.position_bias"), past_frames, future_frames);
  h += linear(attended, tensor(p + "attention.out_proj.weight"),
              tensor(p + "attention.out_proj.bias"));
  h += feed_forward(h, tensor, p, "norm2");
  return h;
}

Matrix sigmoid(const Matrix& x) {
  return (1.0f / (1.0f + (-x.array()).exp())).matrix();
}

}  // namespace orate::face::detail
