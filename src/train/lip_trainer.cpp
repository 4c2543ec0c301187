// The lip network in libtorch and its training loop (the shared modules: torch_modules.hpp).
#include <algorithm>
#include <cmath>
#include <numbers>
#include <random>

#include "orate/core/error.hpp"
#include "orate/core/log.hpp"
#include "orate/train/lip_training.hpp"
#include "torch_modules.hpp"

namespace orate::train {

namespace {

using torch::indexing::Slice;

using detail::Block;

detail::AttentionShape attention_shape(const face::LipModelConfig& c) {
  return {c.model_dim, c.heads, c.past_frames, c.future_frames, true};
}

struct LipNetImpl : torch::nn::Module {
  LipNetImpl(const face::LipModelConfig& c, const std::vector<float>& mean,
             const std::vector<float>& stddev)
      : config(c),
        phoneme_embedding(
            register_module("phoneme_embedding",
                            torch::nn::Embedding(face::lip_model_phoneme_count(), c.phoneme_dim))),
        input(register_module("input",
                              torch::nn::Linear(c.audio_dim() + c.phoneme_dim, c.model_dim))),
        final_norm(register_module("final_norm", detail::layer_norm(c.model_dim))),
        output(register_module(
            "output", torch::nn::Linear(c.model_dim, static_cast<long>(c.outputs.size())))) {
    layers = register_module("layers", torch::nn::ModuleList());
    for (int l = 0; l < c.layers; ++l) layers->push_back(Block(attention_shape(c), c.ffn_dim));
    audio_mean = register_buffer("audio_mean", torch::tensor(mean));
    audio_stddev = register_buffer("audio_stddev", torch::tensor(stddev));
  }

  // audio [B, T, A] raw, phonemes [B, T] ids → [B, T, C] in (0, 1).
  // In training, `noise` (standard deviations of the normalised features) is added to the audio
  // and `dropout` applied to each block's residual branches; evaluation uses neither.
  torch::Tensor forward(const torch::Tensor& audio, const torch::Tensor& phonemes, double noise = 0,
                        double dropout = 0) {
    auto normalised = (audio - audio_mean) / audio_stddev;
    if (is_training() && noise > 0) normalised = normalised + noise * torch::randn_like(normalised);
    auto x = torch::cat({normalised, phoneme_embedding(phonemes)}, -1);
    x = input(x);
    for (const auto& layer : *layers) x = layer->as<Block>()->forward(x, dropout);
    return torch::sigmoid(output(final_norm(x)));
  }

  face::LipModelConfig config;
  torch::nn::Embedding phoneme_embedding;
  torch::nn::Linear input;
  torch::nn::ModuleList layers;
  torch::nn::LayerNorm final_norm;
  torch::nn::Linear output;
  torch::Tensor audio_mean, audio_stddev;
};
TORCH_MODULE(LipNet);

face::LipModelWeights export_weights(LipNet& net, const std::vector<float>& mean,
                                     const std::vector<float>& stddev) {
  face::LipModelWeights w;
  w.config = net->config;
  w.audio_mean = mean;
  w.audio_stddev = stddev;
  w.tensors = detail::export_tensors(*net, face::lip_model_tensor_shapes(w.config), "lip network");
  return w;
}

// A batch of windows: audio [B, T, A], phonemes [B, T], targets [B, T, C].
struct Batch {
  torch::Tensor audio, phonemes, targets;
};

using Window = detail::Window<Recording>;

Batch make_batch(const std::vector<Window>& windows, int frames, const face::LipModelConfig& c,
                 const std::vector<bool>& drop_phonemes, const std::vector<bool>& drop_audio,
                 const std::vector<float>& silence) {
  const long b = static_cast<long>(windows.size()), a = c.audio_dim(),
             ch = static_cast<long>(c.outputs.size());
  auto audio = torch::empty({b, frames, a});
  auto phonemes = torch::zeros({b, frames}, torch::kLong);
  auto targets = torch::empty({b, frames, ch});
  auto* pa = audio.data_ptr<float>();
  auto* pp = phonemes.data_ptr<long>();
  auto* pt = targets.data_ptr<float>();
  for (long i = 0; i < b; ++i) {
    const auto& r = *windows[static_cast<std::size_t>(i)].recording;
    const int s = windows[static_cast<std::size_t>(i)].start;
    for (int t = 0; t < frames; ++t) {
      const auto f = static_cast<std::size_t>(s + t);
      float* dst = pa + (i * frames + t) * a;
      if (drop_audio[static_cast<std::size_t>(i)])
        std::copy(silence.begin(), silence.end(), dst);
      else
        std::copy_n(r.inputs.audio.data() + f * static_cast<std::size_t>(a), a, dst);
      pp[i * frames + t] = drop_phonemes[static_cast<std::size_t>(i)] ? 0 : r.inputs.phonemes[f];
      std::copy_n(r.targets.data() + f * static_cast<std::size_t>(ch), ch,
                  pt + (i * frames + t) * ch);
    }
  }
  return {audio, phonemes, targets};
}

// Equation 1 of the paper: per-frame Euclidean distance of the shapes plus that of the
// frame-to-frame velocities, averaged over frames. Channels are weighted by `channel_weight`
// (1 / their spread in the training targets), so a channel that moves little (a smile in lip
// capture) counts as much as the jaw instead of drowning in its error. Plus correlation_weight
// times the mean of 1 - Pearson r over the channels that move in the batch (TrainOptions).
torch::Tensor lip_loss(const torch::Tensor& predicted, const torch::Tensor& target,
                       const torch::Tensor& channel_weight, double motion_weight,
                       double correlation_weight) {
  constexpr double kEpsilon = 1e-8;  // keeps the norm's gradient finite at zero
  auto shape = (((predicted - target) * channel_weight).square().sum(-1) + kEpsilon).sqrt().mean();
  auto dp = predicted.index({Slice(), Slice(1)}) - predicted.index({Slice(), Slice(0, -1)});
  auto dt = target.index({Slice(), Slice(1)}) - target.index({Slice(), Slice(0, -1)});
  auto motion = (((dp - dt) * channel_weight).square().sum(-1) + kEpsilon).sqrt().mean();
  auto loss = shape + motion_weight * motion;
  if (correlation_weight > 0) {
    // Per channel over every frame of the batch; channels that hardly move in it are left out.
    constexpr double kMinSpread = 1e-3;
    auto p = predicted.reshape({-1, predicted.size(-1)});
    auto t = target.reshape({-1, target.size(-1)});
    auto pc = p - p.mean(0, true), tc = t - t.mean(0, true);
    auto t_spread = tc.square().mean(0).sqrt();
    auto r = (pc * tc).mean(0) / ((pc.square().mean(0) + 1e-8).sqrt() * (t_spread + 1e-8));
    auto moving = (t_spread > kMinSpread).to(torch::kFloat32);
    loss = loss + correlation_weight * ((1 - r) * moving).sum() / moving.sum().clamp_min(1);
  }
  return loss;
}

void check_options(const TrainOptions& o) {
  check_option("train face", "max_steps", o.max_steps, 1, 1e7);
  check_option("train face", "max_minutes", o.max_minutes, 1e-6, 600);
  check_option("train face", "batch_size", o.batch_size, 1, 4096);
  check_option("train face", "window_frames", o.window_frames, 8, 10000);
  check_option("train face", "learning_rate", o.learning_rate, 1e-7, 1);
  check_option("train face", "motion_weight", o.motion_weight, 0, 100);
  check_option("train face", "correlation_weight", o.correlation_weight, 0, 100);
  check_option("train face", "phoneme_dropout", o.phoneme_dropout, 0, 1);
  check_option("train face", "audio_dropout", o.audio_dropout, 0, 1);
  check_option("train face", "eval_every", o.eval_every, 1, 1e6);
  check_option("train face", "patience", o.patience, 1, 1e6);
  check_option("train face", "threads", o.threads, 1, 256);
  check_option("train face", "input_noise", o.input_noise, 0, 10);
  check_option("train face", "dropout", o.dropout, 0, 0.9);
}

}  // namespace

face::LipModelWeights train_lip_model(const std::vector<Recording>& train,
                                      const std::vector<Recording>& validation,
                                      const face::LipModelConfig& config,
                                      const TrainOptions& options, TrainReport* report) {
  check_options(options);
  detail::TrainingProgress progress("train face", options.max_steps, options.max_minutes,
                                    options.eval_every, options.patience, options.verbose);
  const int frames = options.window_frames, a = config.audio_dim();
  const auto channels = config.outputs.size();
  const std::vector<const Recording*> usable = detail::usable_recordings(
      train, validation, a, channels, frames, config.fps, "train face");

  // Normalisation statistics over every training frame.
  detail::ColumnMoments audio_moments(static_cast<std::size_t>(a));
  for (const auto& r : train) audio_moments.add_rows(r.inputs.audio);
  const std::vector<float> mean = audio_moments.means(), stddev = audio_moments.stddevs(1e-6);
  // Loss weights per channel: 1 / the standard deviation of its training targets, floored so a
  // channel that never moves is not amplified, and scaled to a mean of 1.
  constexpr double kMinChannelSpread = 0.02;
  std::vector<float> spread(channels);
  {
    detail::ColumnMoments target_moments(channels);
    for (const auto& r : train) target_moments.add_rows(r.targets);
    double total = 0;
    for (std::size_t c = 0; c < channels; ++c) {
      spread[c] = static_cast<float>(1.0 / std::max(target_moments.stddev(c), kMinChannelSpread));
      total += spread[c];
    }
    for (auto& w : spread) w = static_cast<float>(w * static_cast<double>(channels) / total);
  }
  const auto channel_weight = torch::tensor(spread);
  // What audio dropout feeds the network: the quietest frame of the training data.
  std::vector<float> silence(static_cast<std::size_t>(a));
  {
    const Recording* quiet = usable.front();
    int quiet_frame = 0;
    float lowest = INFINITY;
    for (const auto* r : usable)
      for (int i = 0; i < r->inputs.frame_count; ++i) {
        float c0 = r->inputs.audio[static_cast<std::size_t>(i) * a];
        if (c0 < lowest) lowest = c0, quiet = r, quiet_frame = i;
      }
    std::copy_n(quiet->inputs.audio.data() + static_cast<std::size_t>(quiet_frame) * a, a,
                silence.begin());
  }

  torch::manual_seed(options.seed);
  at::set_num_threads(options.threads);
  std::mt19937_64 rng(options.seed);
  LipNet net(config, mean, stddev);
  torch::optim::Adam optimizer(net->parameters(), torch::optim::AdamOptions(options.learning_rate));

  // Validation windows tile each recording (the last one aligned to its end), phonemes as recorded.
  // Validation windows tile each recording (the last one aligned to its end), phonemes as recorded.
  auto validation_windows = detail::tile_windows(validation, frames, frames);
  auto validation_loss = [&]() {
    torch::NoGradGuard no_grad;
    net->eval();
    auto batch_loss = [&](const std::vector<Window>& part) {
      std::vector<bool> no(part.size(), false);
      auto b = make_batch(part, frames, config, no, no, silence);
      return lip_loss(net(b.audio, b.phonemes), b.targets, channel_weight, options.motion_weight,
                      options.correlation_weight)
          .item<double>();
    };
    double loss = detail::mean_loss_in_batches(validation_windows, batch_loss);
    net->train();
    return loss;
  };

  // Windows are drawn in proportion to each recording's length.
  std::vector<double> weights;
  for (const auto* r : usable) weights.push_back(r->inputs.frame_count - frames + 1);
  std::discrete_distribution<std::size_t> pick_recording(weights.begin(), weights.end());
  std::uniform_real_distribution<double> unit(0.0, 1.0);

  for (int step = 1; step <= options.max_steps; ++step) {
    detail::set_cosine_learning_rate(optimizer, options.learning_rate, step, options.max_steps);
    std::vector<Window> windows;
    std::vector<bool> drop_phonemes, drop_audio;
    for (int i = 0; i < options.batch_size; ++i) {
      const auto* r = usable[pick_recording(rng)];
      std::uniform_int_distribution<int> start(0, r->inputs.frame_count - frames);
      windows.push_back({r, start(rng)});
      bool no_phonemes = !r->has_phonemes || unit(rng) < options.phoneme_dropout;
      drop_phonemes.push_back(no_phonemes);
      drop_audio.push_back(!no_phonemes && unit(rng) < options.audio_dropout);
    }
    auto batch = make_batch(windows, frames, config, drop_phonemes, drop_audio, silence);
    optimizer.zero_grad();
    auto loss = lip_loss(net(batch.audio, batch.phonemes, options.input_noise, options.dropout),
                         batch.targets, channel_weight, options.motion_weight,
                         options.correlation_weight);
    loss.backward();
    torch::nn::utils::clip_grad_norm_(net->parameters(), 1.0);
    optimizer.step();
    if (!progress.after_step(step, loss, *net, !validation_windows.empty(), validation_loss)) break;
  }
  auto done = progress.finish(*net);
  if (report) *report = done;
  return export_weights(net, mean, stddev);
}

std::vector<float> torch_lip_forward(const face::LipModelWeights& weights,
                                     const face::LipInputs& inputs) {
  check_lip_model(weights, "lip model");
  LipNet net(weights.config, weights.audio_mean, weights.audio_stddev);
  detail::import_tensors(*net, weights.tensors, "lip model");
  net->eval();
  torch::NoGradGuard no_grad;
  const long frames = inputs.frame_count, a = weights.config.audio_dim();
  auto audio =
      torch::from_blob(const_cast<float*>(inputs.audio.data()), {1, frames, a}, torch::kFloat32);
  std::vector<long> ids(inputs.phonemes.begin(), inputs.phonemes.end());
  auto phonemes = torch::from_blob(ids.data(), {1, frames}, torch::kLong);
  auto out = net(audio, phonemes).contiguous();
  return {out.data_ptr<float>(), out.data_ptr<float>() + out.numel()};
}

}  // namespace orate::train
