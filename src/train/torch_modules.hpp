// The libtorch pieces the trainers share (lip_trainer.cpp, upper_face_trainer.cpp), not public:
// the attention (banded with a learned per-offset bias, or full), the pre-norm banded block, the
// export of named parameters into the runtime's tensors and back, normalisation statistics, the
// learning-rate schedule, the best-weights snapshot and the validation / early-stopping schedule.
// Their Eigen twins are in src/face/transformer.hpp; the parity tests hold the two to 1e-4.
// Including this header includes torch (about 20 s of compile time per file).
#pragma once

#include <torch/torch.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <numbers>
#include <string>
#include <vector>

#include "orate/core/error.hpp"
#include "orate/core/log.hpp"
#include "orate/face/tensor.hpp"
#include "orate/train/lip_training.hpp"

namespace orate::train::detail {

using torch::indexing::Slice;

struct AttentionShape {
  int model_dim = 64;
  int heads = 4;
  int past = 0, future = 0;  // the band of a banded attention
  bool banded = true;        // false: full attention, no position bias
};

struct AttentionImpl : torch::nn::Module {
  explicit AttentionImpl(const AttentionShape& s)
      : shape(s),
        in_proj(register_module("in_proj", torch::nn::Linear(s.model_dim, 3 * s.model_dim))),
        out_proj(register_module("out_proj", torch::nn::Linear(s.model_dim, s.model_dim))) {
    if (s.banded)
      position_bias =
          register_parameter("position_bias", torch::zeros({s.heads, s.past + s.future + 1}));
  }

  // Banded self-attention: x [B, T, D] → [B, T, D]; frame i attends to frames i - past .. i +
  // future.
  torch::Tensor forward(const torch::Tensor& x) {
    const auto batch = x.size(0), frames = x.size(1);
    const int d = shape.model_dim, heads = shape.heads, head_dim = d / heads;
    auto qkv = in_proj(x).view({batch, frames, 3, heads, head_dim}).permute({2, 0, 3, 1, 4});
    auto q = qkv[0], k = qkv[1], v = qkv[2];  // [B, H, T, hd]
    auto positions = torch::arange(frames, torch::kLong);
    auto bias = band_bias(positions, frames);
    auto scores = torch::matmul(q, k.transpose(-2, -1)) / std::sqrt(static_cast<double>(head_dim));
    auto attended = torch::matmul(torch::softmax(scores + bias.unsqueeze(0), -1), v);
    return out_proj(attended.permute({0, 2, 1, 3}).reshape({batch, frames, d}));
  }

  // [H, Q, M]: the position bias of query q (at frame query_frames[q]) for key frame j inside the
  // band, -inf outside.
  torch::Tensor band_bias(const torch::Tensor& query_frames, long keys) {
    auto offset = torch::arange(keys, torch::kLong).unsqueeze(0) - query_frames.unsqueeze(1);
    auto inside = (offset >= -shape.past).logical_and(offset <= shape.future);
    auto index = (offset + shape.past).clamp(0, shape.past + shape.future);
    auto bias = position_bias.index({Slice(), index.flatten()})
                    .view({shape.heads, query_frames.size(0), keys});
    return bias.masked_fill(inside.logical_not().unsqueeze(0), -INFINITY);
  }

  // The rows of in_proj for the queries (0), keys (1) or values (2).
  torch::Tensor project(const torch::Tensor& x, int part) {
    const long d = shape.model_dim;
    return torch::nn::functional::linear(x, in_proj->weight.slice(0, part * d, (part + 1) * d),
                                         in_proj->bias.slice(0, part * d, (part + 1) * d));
  }

  // General attention of queries [B, Q, D] over keys/values [B, M, D] (already projected with
  // project(.., 1) and project(.., 2)), with an optional additive bias [H, Q, M].
  torch::Tensor attend(const torch::Tensor& queries, const torch::Tensor& keys,
                       const torch::Tensor& values, const torch::Tensor& bias = {}) {
    const auto batch = queries.size(0), nq = queries.size(1), nk = keys.size(1);
    const int d = shape.model_dim, heads = shape.heads, head_dim = d / heads;
    auto q = project(queries, 0).view({batch, nq, heads, head_dim}).transpose(1, 2);
    auto k = keys.view({batch, nk, heads, head_dim}).transpose(1, 2);
    auto v = values.view({batch, nk, heads, head_dim}).transpose(1, 2);
    auto scores = torch::matmul(q, k.transpose(-2, -1)) / std::sqrt(static_cast<double>(head_dim));
    if (bias.defined()) scores = scores + bias.unsqueeze(0);
    auto attended = torch::matmul(torch::softmax(scores, -1), v);
    return out_proj(attended.transpose(1, 2).reshape({batch, nq, d}));
  }

  AttentionShape shape;
  torch::nn::Linear in_proj, out_proj;
  torch::Tensor position_bias;
};
TORCH_MODULE(Attention);

struct FeedForwardImpl : torch::nn::Module {
  FeedForwardImpl(int model_dim, int ffn_dim)
      : linear1(register_module("linear1", torch::nn::Linear(model_dim, ffn_dim))),
        linear2(register_module("linear2", torch::nn::Linear(ffn_dim, model_dim))) {}
  torch::Tensor forward(const torch::Tensor& x) { return linear2(torch::relu(linear1(x))); }
  torch::nn::Linear linear1, linear2;
};
TORCH_MODULE(FeedForward);

inline torch::nn::LayerNorm layer_norm(int d) {
  return torch::nn::LayerNorm(torch::nn::LayerNormOptions({d}).eps(1e-5));
}

// Pre-norm block with banded self-attention (face::detail::banded_block).
struct BlockImpl : torch::nn::Module {
  BlockImpl(const AttentionShape& s, int ffn_dim)
      : norm1(register_module("norm1", layer_norm(s.model_dim))),
        attention(register_module("attention", Attention(s))),
        norm2(register_module("norm2", layer_norm(s.model_dim))),
        ffn(register_module("ffn", FeedForward(s.model_dim, ffn_dim))) {}
  torch::Tensor forward(torch::Tensor x, double dropout) {
    x = x + torch::dropout(attention(norm1(x)), dropout, is_training());
    return x + torch::dropout(ffn(norm2(x)), dropout, is_training());
  }
  torch::nn::LayerNorm norm1;
  Attention attention;
  torch::nn::LayerNorm norm2;
  FeedForward ffn;
};
TORCH_MODULE(Block);

// The module's parameters named as `shapes` lists them, copied into those tensors.
inline std::vector<face::Tensor> export_tensors(torch::nn::Module& module,
                                                std::vector<face::Tensor> shapes,
                                                const char* what) {
  auto parameters = module.named_parameters();
  for (auto& t : shapes) {
    auto* p = parameters.find(t.name);
    if (!p) fail("internal: the torch {} has no parameter '{}'", what, t.name);
    auto values = p->detach().to(torch::kFloat32).contiguous();
    t.data.assign(values.data_ptr<float>(), values.data_ptr<float>() + values.numel());
  }
  return shapes;
}

inline void import_tensors(torch::nn::Module& module, const std::vector<face::Tensor>& tensors,
                           const char* what) {
  torch::NoGradGuard no_grad;
  auto parameters = module.named_parameters();
  for (const auto& t : tensors) {
    auto* p = parameters.find(t.name);
    if (!p) fail("{} tensor '{}' has no place in the torch network", what, t.name);
    std::vector<long> shape(t.shape.begin(), t.shape.end());
    p->copy_(torch::from_blob(const_cast<float*>(t.data.data()), shape, torch::kFloat32));
  }
}

// Mean and standard deviation per column of frame-major rows, accumulated in double.
class ColumnMoments {
 public:
  explicit ColumnMoments(std::size_t columns) : sum_(columns), sum2_(columns) {}
  void add(const float* row) {
    for (std::size_t k = 0; k < sum_.size(); ++k) {
      const double v = row[k];
      sum_[k] += v;
      sum2_[k] += v * v;
    }
    ++count_;
  }
  void add_rows(const std::vector<float>& rows) {
    for (std::size_t i = 0; i + sum_.size() <= rows.size(); i += sum_.size()) add(rows.data() + i);
  }
  double mean(std::size_t k) const { return sum_[k] / count_; }
  // The population standard deviation, its variance floored at `min_variance`.
  double stddev(std::size_t k, double min_variance = 0.0) const {
    const double m = mean(k);
    return std::sqrt(std::max(sum2_[k] / count_ - m * m, min_variance));
  }
  double count() const { return count_; }
  // Every column's mean and standard deviation (variance floored at `min_variance`), as floats.
  std::vector<float> means() const {
    std::vector<float> out(sum_.size());
    for (std::size_t k = 0; k < out.size(); ++k) out[k] = static_cast<float>(mean(k));
    return out;
  }
  std::vector<float> stddevs(double min_variance = 0.0) const {
    std::vector<float> out(sum_.size());
    for (std::size_t k = 0; k < out.size(); ++k) out[k] = static_cast<float>(stddev(k, min_variance));
    return out;
  }

 private:
  std::vector<double> sum_, sum2_;
  double count_ = 0;
};

// Checks that every recording's features and targets have the model's layout (audio_dim and
// channels per frame), then returns the training recordings at least `frames` long; throws
// orate::Error naming the recording, or `command` when none is long enough.
template <typename Recording>
std::vector<const Recording*> usable_recordings(const std::vector<Recording>& train,
                                                const std::vector<Recording>& validation,
                                                int audio_dim, std::size_t channels, int frames,
                                                double fps, const char* command) {
  for (const auto* set : {&train, &validation})
    for (const auto& r : *set)
      if (r.inputs.audio.size() != static_cast<std::size_t>(r.inputs.frame_count) * static_cast<std::size_t>(audio_dim) ||
          r.targets.size() != static_cast<std::size_t>(r.inputs.frame_count) * channels)
        fail("{}: its features or targets do not match the model's layout", r.name);
  std::vector<const Recording*> usable;
  for (const auto& r : train)
    if (r.inputs.frame_count >= frames) usable.push_back(&r);
  if (usable.empty())
    fail("{}: no training recording is at least {} frames long ({:.1f} s)", command, frames,
         frames / fps);
  return usable;
}

// A training window: `frames` frames of a recording from `start` (the length is the trainer's).
template <typename Recording>
struct Window {
  const Recording* recording;
  int start;
};

// Windows of `frames` frames tiling each recording every `stride` frames, the last one aligned to
// its end; recordings shorter than `frames` give none.
template <typename Recording>
std::vector<Window<Recording>> tile_windows(const std::vector<Recording>& recordings, int frames,
                                            int stride) {
  std::vector<Window<Recording>> out;
  for (const auto& r : recordings) {
    if (r.inputs.frame_count < frames) continue;
    for (int s = 0;; s += stride) {
      int start = std::min(s, r.inputs.frame_count - frames);
      out.push_back({&r, start});
      if (start + frames >= r.inputs.frame_count) break;
    }
  }
  return out;
}

// The mean over `windows` of `loss(part)` (a batch's mean loss), evaluated in batches of 64.
template <typename W, typename Loss>
double mean_loss_in_batches(const std::vector<W>& windows, Loss&& loss) {
  constexpr std::size_t kBatch = 64;
  double total = 0;
  for (std::size_t i = 0; i < windows.size(); i += kBatch) {
    std::vector<W> part(windows.begin() + static_cast<long>(i),
                        windows.begin() + static_cast<long>(std::min(windows.size(), i + kBatch)));
    total += loss(part) * static_cast<double>(part.size());
  }
  return total / static_cast<double>(windows.size());
}

// Adam's learning rate at `step` (1-based) of `steps`: cosine decay from `base` to 5% of it.
inline void set_cosine_learning_rate(torch::optim::Adam& optimizer, double base, int step,
                                     int steps) {
  const double progress = static_cast<double>(step - 1) / steps;
  const double lr = base * (0.05 + 0.95 * 0.5 * (1 + std::cos(std::numbers::pi * progress)));
  for (auto& group : optimizer.param_groups())
    static_cast<torch::optim::AdamOptions&>(group.options()).lr(lr);
}

// The parameters of the best validation pass so far, put back at the end.
class BestWeights {
 public:
  void keep(torch::nn::Module& module) {
    state_.clear();
    for (const auto& p : module.parameters()) state_.push_back(p.detach().clone());
  }
  void restore(torch::nn::Module& module) const {
    if (state_.empty()) return;
    torch::NoGradGuard no_grad;
    auto parameters = module.parameters();
    for (std::size_t i = 0; i < parameters.size(); ++i) parameters[i].copy_(state_[i]);
  }

 private:
  std::vector<torch::Tensor> state_;
};

// The schedule both trainers share: a validation pass every eval_every steps and at the last
// step (max_steps or the max_minutes budget), early stopping after `patience` passes without
// improvement, the best pass's weights restored at the end, and the report.
class TrainingProgress {
 public:
  TrainingProgress(std::string what, int max_steps, double max_minutes, int eval_every,
                   int patience, bool verbose)
      : what_(std::move(what)),
        max_steps_(max_steps),
        max_minutes_(max_minutes),
        eval_every_(eval_every),
        patience_(patience),
        verbose_(verbose) {}

  // After optimiser step `step` (1-based) with its training loss; `validate` returns the
  // validation loss (none when `has_validation` is false). False: stop training.
  template <typename Validate>
  bool after_step(int step, const torch::Tensor& loss, torch::nn::Module& module,
                  bool has_validation, Validate&& validate) {
    report_.steps = step;
    const double minutes = elapsed_seconds() / 60;
    const bool last = step == max_steps_ || minutes >= max_minutes_;
    if (step % eval_every_ == 0 || last) {
      if (!has_validation) {
        report_.best_step = step;
      } else {
        const double v = validate();
        if (verbose_)
          log::info("{}: step {}, training loss {:.4f}, validation loss {:.4f}, {:.1f} min", what_,
                    step, loss.item<double>(), v, minutes);
        if (v < best_) {
          best_ = v;
          report_.best_step = step;
          report_.best_validation_loss = v;
          stale_ = 0;
          best_weights_.keep(module);
        } else if (++stale_ >= patience_) {
          report_.stopped_early = true;
          return false;
        }
      }
    }
    return !last;
  }

  // Puts the best pass's weights back and returns the report.
  TrainReport finish(torch::nn::Module& module) {
    best_weights_.restore(module);
    report_.seconds = elapsed_seconds();
    return report_;
  }

 private:
  double elapsed_seconds() const {
    return std::chrono::duration<double>(std::chrono::steady_clock::now() - started_).count();
  }
  std::string what_;
  int max_steps_;
  double max_minutes_;
  int eval_every_, patience_;
  bool verbose_;
  std::chrono::steady_clock::time_point started_ = std::chrono::steady_clock::now();
  TrainReport report_;
  double best_ = INFINITY;
  int stale_ = 0;
  BestWeights best_weights_;
};

}  // namespace orate::train::detail
