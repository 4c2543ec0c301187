// The learned rhythmic upper face (the paper's): an audio encoder over the speech features, an
// encoder of the last frames of upper-face motion, and a transformer decoder that predicts the
// next frames from both, autoregressively (its predictions become the next history). Plain C++
// (Eigen); the weights come from `orate train upper-face` (src/train, libtorch).
//
//   auto model = orate::face::LearnedUpperFace::load("assets/models/upper_face.oupf");
//   orate::face::UpperFaceInput input{speech, features, cues, lips, /*seed=*/3};
//   orate::face::FaceTrack upper = model.animate(input);  // like ProsodyUpperFace
//
// Network (docs/face.md, "The learned upper face"):
// - audio encoder: per frame [normalised MFCC, log-mel, pitch in semitones above the speaker's
//   median (0 unvoiced), voicing, accent envelope] → linear → `encoder_layers` pre-norm blocks of
//   banded self-attention (encoder_past before, encoder_future after) → layer norm;
// - motion-history encoder: the last history_frames frames of the output channels → linear +
//   a learned position embedding → layer norm (the decoder's memory);
// - decoder: chunk_frames learned query tokens, per layer attending over [memory; queries], then
//   over the audio encodings of the frames around each query's own frame (cross_past before,
//   cross_future after, a learned bias per head and offset), then a feed-forward; layer norm →
//   linear → sigmoid: the next chunk_frames frames of every output channel.
// Lookahead (the most audio a streaming caller waits for):
// encoder_layers × encoder_future + chunk_frames − 1 + cross_future frames (0.47 s by default).
//
// The seed draws the initial history (the training mean pose ± half its spread, per channel) and
// small Gaussian noise (history_noise, the same as in training) on every predicted frame before it
// is fed back: the same seed gives the same track, another seed another one.
//
// Weights file (version kUpperFaceModelFormatVersion, little-endian): "ORUPFMDL", u32 version,
// u32 size of the rest, then the config, the audio normalisation statistics, the output channels'
// mean and spread, named float32 tensors, "END!". Another version, a truncated file, a tensor of
// the wrong name or shape: orate::Error naming the file and what is wrong.
#pragma once

#include <cstdint>
#include <filesystem>
#include <span>
#include <string>
#include <vector>

#include "orate/audio/features.hpp"
#include "orate/face/tensor.hpp"
#include "orate/face/upper_face.hpp"

namespace orate::face {

inline constexpr std::uint32_t kUpperFaceModelFormatVersion = 1;

// Per-frame prosodic inputs after the MFCC and log-mel: semitones, voicing, accent envelope.
inline constexpr int kUpperFaceProsodyInputs = 3;

struct UpperFaceModelConfig {
  // Audio features the model reads (audio::FeatureOptions of the same names).
  double fps = 30.0;
  int n_mels = 40;
  int n_mfcc = 13;
  double window_seconds = 0.025;
  double mel_fmin = 20.0;
  double mel_fmax = 7600.0;
  // Network size.
  int model_dim = 48;  // divisible by heads
  int heads = 4;
  int ffn_dim = 96;
  int encoder_layers = 1;
  int encoder_past = 15;  // audio encoder's attention band
  int encoder_future = 7;
  int decoder_layers = 1;
  int history_frames = 10;  // motion history the decoder reads
  int chunk_frames = 5;     // frames predicted per decoder pass; <= cross_past + 1
  int cross_past = 8;       // audio frames before / after a query's frame it attends to
  int cross_future = 3;
  float history_noise = 0.02f;      // std of the noise on fed-back frames (training and inference)
  std::vector<BlendShape> outputs;  // the channels predicted, in this order
  std::string description;          // what the weights were trained on (free text)

  int audio_dim() const { return n_mfcc + n_mels + kUpperFaceProsodyInputs; }
  int lookahead_frames() const {
    return encoder_layers * encoder_future + chunk_frames - 1 + cross_future;
  }
  double lookahead_seconds() const { return lookahead_frames() / fps; }
};

struct UpperFaceModelWeights {
  UpperFaceModelConfig config;
  std::vector<float> audio_mean;    // audio_dim() values
  std::vector<float> audio_stddev;  // > 0
  std::vector<float> pose_mean;     // outputs.size(): the training targets' mean pose
  std::vector<float> pose_stddev;   // >= 0: their spread
  std::vector<Tensor> tensors;      // the names and shapes upper_face_model_tensor_shapes() lists

  const Tensor& tensor(const std::string& name) const;  // throws orate::Error when absent
};

// Every tensor the network needs for `config`, in file order, with its shape.
std::vector<Tensor> upper_face_model_tensor_shapes(const UpperFaceModelConfig& config);

// Checks the config (ranges), the statistics and every tensor's name and shape; throws orate::Error
// naming `source` and the first problem.
void check_upper_face_model(const UpperFaceModelWeights& weights, const std::string& source);

void write_upper_face_model(const std::filesystem::path& file,
                            const UpperFaceModelWeights& weights);
UpperFaceModelWeights read_upper_face_model(const std::filesystem::path& file);
std::string serialize_upper_face_model(const UpperFaceModelWeights& weights);
UpperFaceModelWeights parse_upper_face_model(const std::string& bytes, const std::string& source);

// The feature options the model was trained with.
audio::FeatureOptions upper_face_feature_options(const UpperFaceModelConfig& config);

// Raw (unnormalised) inputs: frame_count x audio_dim(), MFCC, log-mel, then the prosodic three.
struct UpperFaceInputs {
  int frame_count = 0;
  std::vector<float> audio;
};
UpperFaceInputs make_upper_face_inputs(const audio::Features& features);

// The randomness of one rollout: the initial history (history_frames x outputs) and the noise
// added to each predicted frame before it is fed back (frame_count x outputs).
struct UpperFaceNoise {
  std::vector<float> initial_history;
  std::vector<float> history_noise;
};
UpperFaceNoise upper_face_noise(const UpperFaceModelWeights& weights, int frame_count,
                                std::uint64_t seed);

class LearnedUpperFace final : public UpperFaceModel {
 public:
  explicit LearnedUpperFace(UpperFaceModelWeights weights);  // checks them
  static LearnedUpperFace load(const std::filesystem::path& file);

  std::string_view name() const override { return "learned"; }
  const UpperFaceModelConfig& config() const { return weights_.config; }
  const UpperFaceModelWeights& weights() const { return weights_; }

  // The autoregressive rollout: frame_count x outputs.size() weights in [0, 1], frame-major.
  std::vector<float> run(const UpperFaceInputs& inputs, const UpperFaceNoise& noise) const;

  // Features at the model's settings from input.speech's audio, the rollout with the noise of
  // input.seed, then the output channels sampled (linearly) at input.grid's frames. Throws
  // orate::Error when the speech has no audio.
  FaceTrack animate(const UpperFaceInput& input) const override;

 private:
  UpperFaceModelWeights weights_;
};

// The paper's equation 2 without the "1 −": the SSIM of two equally sized images (here frames x
// channels of weights, frame-major), with the image means, variances and covariance over all
// their values and the standard constants for a dynamic range of 1, C1 = 0.01², C2 = 0.03²
// (the training loss uses the same).
inline constexpr double kSsimC1 = 0.01 * 0.01, kSsimC2 = 0.03 * 0.03;
double upper_face_ssim(std::span<const float> predicted, std::span<const float> target);

// The mean SSIM of the windows of `window` frames (all channels) starting every `stride` frames
// (the last one aligned to the end); one window when the tracks are shorter. frame-major inputs
// of frames x channels.
double mean_window_ssim(std::span<const float> predicted, std::span<const float> target,
                        int channels, int window = 30, int stride = 15);

}  // namespace orate::face
