// The learned upper face in libtorch (the same network as face/upper_face_model.cpp) and its
// training loop: teacher forcing with scheduled sampling and noise on the history, loss 1 − SSIM
// (the paper's equation 2) + a small L2 term over autoregressive rollouts.
#include <algorithm>
#include <cmath>
#include <random>

#include "orate/core/error.hpp"
#include "orate/core/log.hpp"
#include "orate/train/upper_face_training.hpp"
#include "torch_modules.hpp"

namespace orate::train {

namespace {

using detail::Attention;
using detail::AttentionShape;
using detail::Block;
using detail::FeedForward;
using torch::indexing::Slice;

struct DecoderLayerImpl : torch::nn::Module {
  explicit DecoderLayerImpl(const face::UpperFaceModelConfig& c)
      : norm1(register_module("norm1", detail::layer_norm(c.model_dim))),
        self_attention(register_module(
            "self_attention", Attention(AttentionShape{c.model_dim, c.heads, 0, 0, false}))),
        norm2(register_module("norm2", detail::layer_norm(c.model_dim))),
        cross_attention(register_module(
            "cross_attention",
            Attention(AttentionShape{c.model_dim, c.heads, c.cross_past, c.cross_future, true}))),
        norm3(register_module("norm3", detail::layer_norm(c.model_dim))),
        ffn(register_module("ffn", FeedForward(c.model_dim, c.ffn_dim))) {}

  // queries [B, K, D] over the motion memory [B, H, D] and the audio's keys and values of this
  // layer [B, T, D]; `bias` [heads, K, T] bands the audio around each query's frame.
  torch::Tensor forward(torch::Tensor q, const torch::Tensor& memory, const torch::Tensor& keys,
                        const torch::Tensor& values, const torch::Tensor& bias, double dropout) {
    auto y = norm1(q);
    auto context = torch::cat({memory, y}, 1);
    q = q + torch::dropout(self_attention->attend(y, self_attention->project(context, 1),
                                                  self_attention->project(context, 2)),
                           dropout, is_training());
    q = q + torch::dropout(cross_attention->attend(norm2(q), keys, values, bias), dropout,
                           is_training());
    return q + torch::dropout(ffn(norm3(q)), dropout, is_training());
  }

  torch::nn::LayerNorm norm1;
  Attention self_attention;
  torch::nn::LayerNorm norm2;
  Attention cross_attention;
  torch::nn::LayerNorm norm3;
  FeedForward ffn;
};
TORCH_MODULE(DecoderLayer);

struct UpperNetImpl : torch::nn::Module {
  UpperNetImpl(const face::UpperFaceModelConfig& c, const std::vector<float>& mean,
               const std::vector<float>& stddev)
      : config(c),
        audio_input(register_module("audio_input", torch::nn::Linear(c.audio_dim(), c.model_dim))),
        encoder_norm(register_module("encoder_norm", detail::layer_norm(c.model_dim))),
        history_input(register_module(
            "history_input", torch::nn::Linear(static_cast<long>(c.outputs.size()), c.model_dim))),
        history_norm(register_module("history_norm", detail::layer_norm(c.model_dim))),
        final_norm(register_module("final_norm", detail::layer_norm(c.model_dim))),
        output(register_module(
            "output", torch::nn::Linear(c.model_dim, static_cast<long>(c.outputs.size())))) {
    encoder = register_module("encoder", torch::nn::ModuleList());
    for (int l = 0; l < c.encoder_layers; ++l)
      encoder->push_back(Block(
          AttentionShape{c.model_dim, c.heads, c.encoder_past, c.encoder_future, true}, c.ffn_dim));
    decoder = register_module("decoder", torch::nn::ModuleList());
    for (int l = 0; l < c.decoder_layers; ++l) decoder->push_back(DecoderLayer(c));
    history_position =
        register_parameter("history_position", 0.1 * torch::randn({c.history_frames, c.model_dim}));
    query_embedding =
        register_parameter("query_embedding", 0.1 * torch::randn({c.chunk_frames, c.model_dim}));
    audio_mean = register_buffer("audio_mean", torch::tensor(mean));
    audio_stddev = register_buffer("audio_stddev", torch::tensor(stddev));
  }

  // Raw audio features [B, T, A] → per decoder layer the keys and values of the audio [B, T, D].
  std::pair<std::vector<torch::Tensor>, std::vector<torch::Tensor>> encode(
      const torch::Tensor& audio, double noise, double dropout) {
    auto x = (audio - audio_mean) / audio_stddev;
    if (is_training() && noise > 0) x = x + noise * torch::randn_like(x);
    x = audio_input(x);
    for (const auto& layer : *encoder) x = layer->as<Block>()->forward(x, dropout);
    x = encoder_norm(x);
    std::vector<torch::Tensor> keys, values;
    for (const auto& layer : *decoder) {
      auto& cross = layer->as<DecoderLayer>()->cross_attention;
      keys.push_back(cross->project(x, 1));
      values.push_back(cross->project(x, 2));
    }
    return {keys, values};
  }

  // history [B, H, C] → the next chunk_frames frames [B, K, C] in (0, 1), the first at frame
  // `first` of the encoded audio.
  torch::Tensor decode(const std::vector<torch::Tensor>& keys,
                       const std::vector<torch::Tensor>& values, const torch::Tensor& history,
                       long first, double dropout) {
    const long batch = history.size(0), frames = keys.front().size(1);
    auto memory = history_norm(history_input(history) + history_position);
    auto q = query_embedding.unsqueeze(0).expand({batch, config.chunk_frames, config.model_dim});
    auto query_frames = torch::arange(first, first + config.chunk_frames, torch::kLong);
    for (std::size_t l = 0; l < decoder->size(); ++l) {
      auto layer = (*decoder)[l]->as<DecoderLayer>();
      auto bias = layer->cross_attention->band_bias(query_frames, frames);
      q = layer->forward(q, memory, keys[l], values[l], bias, dropout);
    }
    return torch::sigmoid(output(final_norm(q)));
  }

  face::UpperFaceModelConfig config;
  torch::nn::Linear audio_input;
  torch::nn::ModuleList encoder;
  torch::nn::LayerNorm encoder_norm;
  torch::nn::Linear history_input;
  torch::nn::LayerNorm history_norm;
  torch::nn::ModuleList decoder;
  torch::nn::LayerNorm final_norm;
  torch::nn::Linear output;
  torch::Tensor history_position, query_embedding, audio_mean, audio_stddev;
};
TORCH_MODULE(UpperNet);

// 1 − SSIM of each [N, C] image of a batch [B, N, C], averaged, plus l2_weight × the MSE.
torch::Tensor upper_face_loss(const torch::Tensor& predicted, const torch::Tensor& target,
                              double l2_weight) {
  auto mp = predicted.mean({1, 2}, true), mt = target.mean({1, 2}, true);
  auto dp = predicted - mp, dt = target - mt;
  auto vp = dp.square().mean({1, 2}), vt = dt.square().mean({1, 2}), cov = (dp * dt).mean({1, 2});
  mp = mp.flatten(), mt = mt.flatten();
  auto ssim = (2 * mp * mt + face::kSsimC1) * (2 * cov + face::kSsimC2) /
              ((mp.square() + mt.square() + face::kSsimC1) * (vp + vt + face::kSsimC2));
  return (1 - ssim).mean() + l2_weight * (predicted - target).square().mean();
}

using Window = detail::Window<UpperFaceRecording>;

void check_options(const UpperFaceTrainOptions& o) {
  constexpr const char* kWhat = "train upper-face";
  check_option(kWhat, "max_steps", o.max_steps, 1, 1e7);
  check_option(kWhat, "max_minutes", o.max_minutes, 0, 600, true);
  check_option(kWhat, "batch_size", o.batch_size, 1, 4096);
  check_option(kWhat, "rollout_frames", o.rollout_frames, 1, 10000);
  check_option(kWhat, "learning_rate", o.learning_rate, 1e-7, 1);
  check_option(kWhat, "l2_weight", o.l2_weight, 0, 100);
  check_option(kWhat, "sampling", o.sampling, 0, 1);
  check_option(kWhat, "input_noise", o.input_noise, 0, 10);
  check_option(kWhat, "dropout", o.dropout, 0, 0.9);
  check_option(kWhat, "eval_every", o.eval_every, 1, 1e6);
  check_option(kWhat, "patience", o.patience, 1, 1e6);
  check_option(kWhat, "threads", o.threads, 1, 256);
}

}  // namespace

face::UpperFaceModelWeights train_upper_face_model(
    const std::vector<UpperFaceRecording>& train, const std::vector<UpperFaceRecording>& validation,
    const face::UpperFaceModelConfig& config, const UpperFaceTrainOptions& options,
    TrainReport* report) {
  check_options(options);
  if (config.outputs.empty() || config.heads < 1 || config.model_dim % config.heads != 0 ||
      config.cross_past < config.chunk_frames - 1)
    fail(
        "train upper-face: the network configuration is invalid (needs outputs, model_dim "
        "divisible by heads, cross_past >= chunk_frames - 1)");
  detail::TrainingProgress progress("train upper-face", options.max_steps, options.max_minutes,
                                    options.eval_every, options.patience, options.verbose);
  const int a = config.audio_dim(), H = config.history_frames, K = config.chunk_frames;
  const auto channels = config.outputs.size();
  const long C = static_cast<long>(channels);
  // Whole chunks cover the rollout; the window adds the history before and the lookahead after.
  const int chunks = (options.rollout_frames + K - 1) / K, rollout = chunks * K;
  const int window = H + rollout + config.lookahead_frames();
  const std::vector<const UpperFaceRecording*> usable = detail::usable_recordings(
      train, validation, a, channels, window, config.fps, "train upper-face");

  detail::ColumnMoments audio_moments(static_cast<std::size_t>(a)), pose_moments(channels);
  for (const auto& r : train) {
    audio_moments.add_rows(r.inputs.audio);
    pose_moments.add_rows(r.targets);
  }
  const std::vector<float> mean = audio_moments.means(), stddev = audio_moments.stddevs(1e-6);

  torch::manual_seed(options.seed);
  at::set_num_threads(options.threads);
  std::mt19937_64 rng(options.seed);
  UpperNet net(config, mean, stddev);
  torch::optim::Adam optimizer(net->parameters(), torch::optim::AdamOptions(options.learning_rate));

  // Batches: audio [B, window, A] and targets [B, window, C] of each window.
  auto make_batch = [&](const std::vector<Window>& windows) {
    const long b = static_cast<long>(windows.size());
    auto audio = torch::empty({b, window, a});
    auto targets = torch::empty({b, window, C});
    for (long i = 0; i < b; ++i) {
      const auto& w = windows[static_cast<std::size_t>(i)];
      std::copy_n(w.recording->inputs.audio.data() + static_cast<std::size_t>(w.start) * a,
                  static_cast<std::size_t>(window) * a, audio.data_ptr<float>() + i * window * a);
      std::copy_n(w.recording->targets.data() + static_cast<std::size_t>(w.start) * channels,
                  static_cast<std::size_t>(window) * channels,
                  targets.data_ptr<float>() + i * window * C);
    }
    return std::pair{audio, targets};
  };
  // The rollout over a batch: history from the targets (plus noise) before frame H, then chunk by
  // chunk; a batch item's next history holds its own predictions with probability `sampling`.
  auto roll = [&](const torch::Tensor& audio, const torch::Tensor& targets, double sampling,
                  double noise, double dropout) {
    auto [keys, values] = net->encode(audio, noise, dropout);
    const long b = audio.size(0);
    auto noisy = [&](const torch::Tensor& x) {
      return (x + config.history_noise * torch::randn_like(x)).clamp(0, 1);
    };
    std::vector<torch::Tensor> motion = {noisy(targets.index({Slice(), Slice(0, H)}))};
    std::vector<torch::Tensor> predicted;
    for (int chunk = 0; chunk < chunks; ++chunk) {
      const long first = H + chunk * K;
      auto history = torch::cat(motion, 1);
      history = history.index({Slice(), Slice(history.size(1) - H)});
      auto p = net->decode(keys, values, history, first, dropout);
      predicted.push_back(p);
      auto truth = targets.index({Slice(), Slice(first, first + K)});
      auto own = torch::rand({b, 1, 1}) < sampling;
      motion.push_back(noisy(torch::where(own, p.detach(), truth)));
    }
    return std::pair{torch::cat(predicted, 1), targets.index({Slice(), Slice(H, H + rollout)})};
  };

  auto validation_windows = detail::tile_windows(validation, window, rollout);
  auto validation_loss = [&]() {
    torch::NoGradGuard no_grad;
    net->eval();
    // Fixed noise on the history, so passes compare alike.
    torch::manual_seed(options.seed + 1000);
    auto batch_loss = [&](const std::vector<Window>& part) {
      auto [audio, targets] = make_batch(part);
      auto [p, t] = roll(audio, targets, 1.0, 0.0, 0.0);
      return upper_face_loss(p, t, options.l2_weight).item<double>();
    };
    double loss = detail::mean_loss_in_batches(validation_windows, batch_loss);
    net->train();
    return loss;
  };

  std::vector<double> weights;
  for (const auto* r : usable) weights.push_back(r->inputs.frame_count - window + 1);
  std::discrete_distribution<std::size_t> pick_recording(weights.begin(), weights.end());

  for (int step = 1; step <= options.max_steps; ++step) {
    detail::set_cosine_learning_rate(optimizer, options.learning_rate, step, options.max_steps);
    const double sampling =
        options.sampling * std::min(1.0, 2.0 * (step - 1) / static_cast<double>(options.max_steps));
    std::vector<Window> windows;
    for (int i = 0; i < options.batch_size; ++i) {
      const auto* r = usable[pick_recording(rng)];
      std::uniform_int_distribution<int> start(0, r->inputs.frame_count - window);
      windows.push_back({r, start(rng)});
    }
    auto [audio, targets] = make_batch(windows);
    optimizer.zero_grad();
    auto [p, t] = roll(audio, targets, sampling, options.input_noise, options.dropout);
    auto loss = upper_face_loss(p, t, options.l2_weight);
    loss.backward();
    torch::nn::utils::clip_grad_norm_(net->parameters(), 1.0);
    optimizer.step();
    if (!progress.after_step(step, loss, *net, !validation_windows.empty(), validation_loss)) break;
  }
  auto done = progress.finish(*net);
  if (report) *report = done;

  face::UpperFaceModelWeights w;
  w.config = config;
  w.audio_mean = mean;
  w.audio_stddev = stddev;
  w.pose_mean = pose_moments.means();
  w.pose_stddev = pose_moments.stddevs();
  w.tensors = detail::export_tensors(*net, face::upper_face_model_tensor_shapes(config),
                                     "upper-face network");
  return w;
}

std::vector<float> torch_upper_face_rollout(const face::UpperFaceModelWeights& weights,
                                            const face::UpperFaceInputs& inputs,
                                            const face::UpperFaceNoise& noise) {
  check_upper_face_model(weights, "upper-face model");
  const auto& c = weights.config;
  UpperNet net(c, weights.audio_mean, weights.audio_stddev);
  detail::import_tensors(*net, weights.tensors, "upper-face model");
  net->eval();
  torch::NoGradGuard no_grad;
  const long frames = inputs.frame_count, a = c.audio_dim(),
             C = static_cast<long>(c.outputs.size());
  const int H = c.history_frames, K = c.chunk_frames;
  if (frames == 0) return {};
  auto audio =
      torch::from_blob(const_cast<float*>(inputs.audio.data()), {1, frames, a}, torch::kFloat32);
  auto [keys, values] = net->encode(audio, 0.0, 0.0);
  auto motion = torch::zeros({H + frames, C});
  motion.index_put_(
      {Slice(0, H)},
      torch::from_blob(const_cast<float*>(noise.initial_history.data()), {H, C}, torch::kFloat32));
  auto feedback = torch::from_blob(const_cast<float*>(noise.history_noise.data()), {frames, C},
                                   torch::kFloat32);
  auto out = torch::zeros({frames, C});
  for (long t = 0; t < frames; t += K) {
    auto history = motion.index({Slice(t, t + H)}).unsqueeze(0);
    auto p = net->decode(keys, values, history, t, 0.0)[0];
    const long n = std::min<long>(K, frames - t);
    out.index_put_({Slice(t, t + n)}, p.index({Slice(0, n)}));
    motion.index_put_({Slice(H + t, H + t + n)},
                      (p.index({Slice(0, n)}) + feedback.index({Slice(t, t + n)})).clamp(0, 1));
  }
  out = out.contiguous();
  return {out.data_ptr<float>(), out.data_ptr<float>() + out.numel()};
}

}  // namespace orate::train
