// Offline training of the learned upper face (face/upper_face_model.hpp) with libtorch.
//
//   auto config = orate::train::default_upper_face_config();
//   auto corpus = orate::train::upper_face_corpus(config, {});       // prosody-model targets
//   auto split = orate::train::split_upper_face_corpus(std::move(corpus), {}, 0.2, /*seed=*/1);
//   orate::train::TrainReport report;
//   auto weights = orate::train::train_upper_face_model(split.train, split.validation, config,
//                                                       {}, &report);
//   orate::face::write_upper_face_model("upper_face.oupf", weights);
//
// Data (docs/training.md, "The learned upper face"): no public paired upper-face capture exists
// here, so the targets are what face::ProsodyUpperFace makes for the synthetic corpus's speech
// (synthetic_utterances(): espeak-ng voices, rates and pitches over the project's sentences),
// with several seeds per utterance, and the text analysis' cues (pipeline::analyze).
#pragma once

#include <cstdint>
#include <filesystem>
#include <string>
#include <vector>

#include "orate/face/upper_face_model.hpp"
#include "orate/train/lip_training.hpp"

namespace orate::train {

struct UpperFaceRecording {
  std::string name;   // "upper/GGG-VOICE-RATEwpm-pPITCH/seedS"
  std::string group;  // "GGG" (the sentence group) or the capture's name: splits keep it together
  face::UpperFaceInputs inputs;
  std::vector<float> targets;  // inputs.frame_count x outputs, frame-major, in [0, 1]
};

face::UpperFaceModelConfig default_upper_face_config();

struct UpperFaceCorpusOptions {
  SyntheticOptions synthetic;                    // which utterances
  std::vector<std::uint64_t> seeds = {1, 2, 3};  // prosody-model seeds: one recording each
  face::ProsodyUpperFaceOptions prosody;
};
// Each utterance analysed by pipeline::analyze (espeak-ng speech, text cues), the model's inputs
// from its audio, and one target track per seed from face::ProsodyUpperFace.
std::vector<UpperFaceRecording> upper_face_corpus(const face::UpperFaceModelConfig& config,
                                                  const UpperFaceCorpusOptions& options);

// Real captures: every NAME.csv (Live Link Face, with the upper-face channels) in `dir` with a
// NAME.wav beside it (starting with the first row): the capture's output channels as targets,
// the WAV's features as inputs. Named "livelink/NAME"; each capture is its own split group.
std::vector<UpperFaceRecording> read_upper_face_livelink(const std::filesystem::path& dir,
                                                         const face::UpperFaceModelConfig& config);

struct UpperFaceSplit {
  std::vector<UpperFaceRecording> train, validation;
};
// By sentence group (so validation text is unseen in training, in every voice): the named groups
// go to validation, else a seeded shuffle of the groups puts `fraction` of them there (at least
// one when there are two or more groups).
UpperFaceSplit split_upper_face_corpus(std::vector<UpperFaceRecording> recordings,
                                       const std::vector<std::string>& validation_groups,
                                       double fraction, std::uint64_t seed);

struct UpperFaceTrainOptions {
  std::uint64_t seed = 1;
  int max_steps = 4000;         // [1, 10^7]
  double max_minutes = 15.0;    // wall-clock budget; (0, 600]
  int batch_size = 16;          // [1, 4096]
  int rollout_frames = 30;      // frames predicted per window (the SSIM image); [1, 10000]
  double learning_rate = 2e-3;  // Adam, cosine-decayed to 5% over max_steps
  double l2_weight = 1.0;       // weight of the mean squared error beside 1 - SSIM; [0, 100]
  // Scheduled sampling: the chance that a chunk's history holds the model's own predictions
  // instead of the targets rises linearly to this over the first half of training; [0, 1].
  double sampling = 0.5;
  double input_noise = 0.1;  // Gaussian noise on the normalised audio features; [0, 10]
  double dropout = 0.1;      // on the residual branches; [0, 0.9]
  int eval_every = 100;      // steps between validation passes; [1, 10^6]
  int patience = 10;         // validation passes without improvement before stopping
  int threads = 1;           // torch intra-op threads; [1, 256]
  bool verbose = false;
};

// Trains from `config` (outputs, sizes) with normalisation and pose statistics from `train`;
// returns the weights of the best validation pass (the last step when `validation` is empty).
// The validation loss is 1 − SSIM + l2_weight × MSE of free autoregressive rollouts (no target
// in the history after the first chunk) over rollout_frames frames.
face::UpperFaceModelWeights train_upper_face_model(
    const std::vector<UpperFaceRecording>& train, const std::vector<UpperFaceRecording>& validation,
    const face::UpperFaceModelConfig& config, const UpperFaceTrainOptions& options,
    TrainReport* report = nullptr);

// The same rollout in libtorch (float32), for the parity test against LearnedUpperFace::run.
std::vector<float> torch_upper_face_rollout(const face::UpperFaceModelWeights& weights,
                                            const face::UpperFaceInputs& inputs,
                                            const face::UpperFaceNoise& noise);

}  // namespace orate::train
