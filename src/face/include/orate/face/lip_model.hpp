// The learned lip model's runtime: a small transformer encoder over per-frame phoneme labels and
// audio features (MFCC + log-mel), predicting the jaw and mouth channels. Plain C++ (Eigen); the
// weights come from `orate train face` (src/train, libtorch), which the runtime never links.
//
//   auto model = orate::face::LipModel::load("assets/models/lips.olip");   // throws on bad files
//   auto lips = model.animate(speech, {});        // FaceTrack; phonemes used when the track has
//   them auto fixed = orate::face::correct_articulation(lips, speech, {});
//
// Network (docs/face.md, "The learned lip model"): input frame = [normalised MFCC, normalised
// log-mel, phoneme embedding] → linear to model_dim → `layers` pre-norm transformer blocks whose
// self-attention is banded (each frame sees past_frames before and future_frames after it, with a
// learned bias per head and offset) → layer norm → linear → sigmoid, one weight per output channel.
// The window of one frame is layers × (past + future) + 1 frames; its lookahead, the most audio a
// streaming caller must wait for, is layers × future_frames (0.47 s by default at 30 fps).
//
// Weights file (version kLipModelFormatVersion, little-endian): "ORLIPMDL", u32 version, u32 size
// of the rest, then the config, the normalisation statistics and named float32 tensors, ending with
// "END!". Another version, a truncated file, a tensor of the wrong name or shape: orate::Error
// naming the file and what is wrong.
#pragma once

#include <cstdint>
#include <filesystem>
#include <string>
#include <vector>

#include "orate/audio/features.hpp"
#include "orate/face/face_track.hpp"
#include "orate/face/tensor.hpp"
#include "orate/speech/speech_track.hpp"

namespace orate::face {

inline constexpr std::uint32_t kLipModelFormatVersion = 1;

struct LipModelConfig {
  // Audio features the model reads (audio::FeatureOptions of the same names).
  double fps = 30.0;
  int n_mels = 40;
  int n_mfcc = 13;
  double window_seconds = 0.025;
  double mel_fmin = 20.0;
  double mel_fmax = 7600.0;
  // Network size.
  int model_dim = 64;  // divisible by heads
  int heads = 4;
  int layers = 2;
  int ffn_dim = 128;
  int phoneme_dim = 16;  // phoneme embedding size
  int past_frames = 15;  // attention band of each layer
  int future_frames = 7;
  std::vector<BlendShape> outputs;  // the channels predicted, in this order
  std::string description;          // what the weights were trained on (free text)

  int audio_dim() const { return n_mfcc + n_mels; }
  int lookahead_frames() const { return layers * future_frames; }
  double lookahead_seconds() const { return lookahead_frames() / fps; }
};

// The jaw and mouth channels (jawForward .. mouthUpperUpRight): what the default model predicts.
std::vector<BlendShape> lip_model_default_outputs();

// Phoneme ids: 0 = no phoneme known (audio only), 1 + index in speech::phoneme_inventory().
int lip_model_phoneme_count();
int lip_model_phoneme_id(std::string_view symbol);  // 0 for a symbol outside the inventory

struct LipModelWeights {
  LipModelConfig config;
  std::vector<float> audio_mean;    // audio_dim() values: MFCC then log-mel
  std::vector<float> audio_stddev;  // > 0
  std::vector<Tensor> tensors;      // the names and shapes lip_model_tensor_shapes() lists

  const Tensor& tensor(const std::string& name) const;  // throws orate::Error when absent
};

// Every tensor the network needs for `config`, in file order, with its shape.
std::vector<Tensor> lip_model_tensor_shapes(const LipModelConfig& config);

// Checks the config (ranges), the statistics and every tensor's name and shape; throws orate::Error
// naming `source` and the first problem.
void check_lip_model(const LipModelWeights& weights, const std::string& source);

void write_lip_model(const std::filesystem::path& file, const LipModelWeights& weights);
LipModelWeights read_lip_model(const std::filesystem::path& file);
std::string serialize_lip_model(const LipModelWeights& weights);
LipModelWeights parse_lip_model(const std::string& bytes, const std::string& source);

// One input sequence: raw (unnormalised) audio features and phoneme ids per frame.
struct LipInputs {
  int frame_count = 0;
  std::vector<float> audio;   // frame_count x audio_dim: MFCC then log-mel
  std::vector<int> phonemes;  // frame_count ids (lip_model_phoneme_id), 0 where unknown
};

// The feature options the model was trained with (its fps, mel bands and range).
audio::FeatureOptions lip_feature_options(const LipModelConfig& config);

// Inputs from features computed with lip_feature_options(); phonemes from `speech` (its timeline on
// the features' clock) when given, else all 0.
LipInputs make_lip_inputs(const audio::Features& features, const speech::SpeechTrack* speech);

struct LipModelOptions {
  double fps = 0.0;          // output rate; 0 = the model's; (0, 1000]
  bool use_phonemes = true;  // false: audio only even when the speech has phonemes
};

class LipModel {
 public:
  explicit LipModel(LipModelWeights weights);  // checks them (check_lip_model)
  static LipModel load(const std::filesystem::path& file);

  const LipModelConfig& config() const { return weights_.config; }
  const LipModelWeights& weights() const { return weights_; }

  // frame_count x outputs.size() weights in [0, 1], frame-major.
  std::vector<float> run(const LipInputs& inputs) const;

  // Features at the model's settings from the speech audio, phonemes when the track has words (and
  // options.use_phonemes), the network, then a FaceTrack at options.fps (linear resampling) with
  // only the output channels written. Throws orate::Error for empty audio or options out of range.
  FaceTrack animate(const speech::SpeechTrack& speech, const LipModelOptions& options = {}) const;

 private:
  LipModelWeights weights_;
};

}  // namespace orate::face
