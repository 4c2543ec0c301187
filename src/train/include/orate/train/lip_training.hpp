// Offline training of the learned lip model (face/lip_model.hpp) with libtorch. Only the
// `orate-train` executable (which `orate train face` runs) and the training tests link this module.
//
//   auto config = orate::train::default_lip_config();
//   auto recordings = orate::train::read_facegood("../shared/data/face/facegood", config);
//   auto synthetic = orate::train::synthetic_corpus(config, {});
//   recordings.insert(recordings.end(), synthetic.begin(), synthetic.end());
//   auto split = orate::train::split_by_recording(recordings, {}, 0.2, /*seed=*/1);
//   orate::train::TrainReport report;
//   auto weights = orate::train::train_lip_model(split.train, split.validation, config, {},
//   &report); orate::face::write_lip_model("lips.olip", weights);
//
// Readers (docs/training.md): FACEGOOD pairs (bs_value/*.npy + wav/*.wav, 30 fps, the valid rows of
// arkit_mapping_from_xlsx.csv onto ARKit), Live Link Face CSV + WAV folders (same file stems), and
// a synthetic corpus made here (espeak-ng voices, rates and pitches over the project's sentences;
// targets from face::coarticulate + face::correct_articulation).
#pragma once

#include <cstdint>
#include <filesystem>
#include <span>
#include <string>
#include <vector>

#include "orate/audio/audio.hpp"
#include "orate/face/face_track.hpp"
#include "orate/face/lip_model.hpp"
#include "orate/speech/tts.hpp"

namespace orate::train {

// One training example: the model's inputs and the target channels (config.outputs) per frame.
struct Recording {
  std::string name;            // unique: the split and the messages use it
  std::string source;          // what it was made from: its own name (or empty) for an
                               // original, the original's name for a speed-perturbed copy
  face::LipInputs inputs;      // raw features; phonemes all 0 when the recording has none
  std::vector<float> targets;  // inputs.frame_count x outputs, frame-major, in [0, 1]
  bool has_phonemes = false;

  bool original() const { return source.empty() || source == name; }  // not a copy
};

face::LipModelConfig default_lip_config();

// A NumPy .npy array (format 1.0/2.0, little-endian float64 or float32, C order, 2-D); Python-2
// style shapes like (3295L, 116L) are accepted. Throws orate::Error naming the file otherwise.
struct NpyMatrix {
  std::size_t rows = 0, cols = 0;
  std::vector<double> data;  // row-major
};
NpyMatrix read_npy(const std::filesystem::path& file);
NpyMatrix parse_npy(const std::string& bytes, const std::string& source);

// Speed perturbation, as speech recognisers are trained with: the audio played `factor` times
// faster (tempo and pitch together), the face track and the phonemes (when given) retimed to
// match. A few minutes of capture so become several speakers and rates. factor in [0.5, 2].
struct SpeedCopy {
  audio::AudioBuffer audio;
  face::FaceTrack track;
  speech::SpeechTrack phonemes;  // empty when none were given
};
SpeedCopy speed_perturb(const audio::AudioBuffer& audio, const face::FaceTrack& track,
                        const speech::SpeechTrack* phonemes, double factor);

// The captured-data readers add, after each recording, one speed-perturbed copy per factor in
// `speeds` (each in [0.5, 2] and not 1), named "NAME@0.90x" with source NAME.

// Pairs bs_value/bs_value_X.npy with wav/X.wav in `dir`, columns named by doc_bsname.txt (its first
// line is the count), mapped by arkit_mapping_from_xlsx.csv. Recordings are named "facegood/X".
std::vector<Recording> read_facegood(const std::filesystem::path& dir,
                                     const face::LipModelConfig& config,
                                     std::span<const double> speeds = {});
// FACEGOOD's 116 columns onto ARKit-52 weights at 30 fps (exposed for the CLI and tests).
face::FaceTrack read_facegood_track(const std::filesystem::path& dir, const std::string& take);

// Every NAME.csv (Live Link Face) in `dir` with a NAME.wav beside it, and the phonemes of a
// NAME.json alignment (orate align) when there is one; named "livelink/NAME".
std::vector<Recording> read_livelink_folder(const std::filesystem::path& dir,
                                            const face::LipModelConfig& config,
                                            std::span<const double> speeds = {});
// The NAME.csv files of such a folder, sorted; throws when there are none or one has no NAME.wav.
std::vector<std::filesystem::path> livelink_captures(const std::filesystem::path& dir);
// A Live Link Face CSV moved to start at 0 (its WAV's first sample is the first row).
face::FaceTrack read_livelink_capture(const std::filesystem::path& csv);

struct SyntheticOptions {
  int sentences = 0;                 // how many of synthetic_sentences() to use; 0 = all
  int sentences_per_recording = 10;  // one recording = one voice over this many sentences
  // Voice conditions: each gets every group of sentences.
  std::vector<std::string> voices = {"", "f3", "m3", "klatt"};
  std::vector<int> rates_wpm = {140, 175, 230};
  std::vector<int> pitches = {35, 50, 70};
};
// The sentence list written for the corpus (English, varied phonemes).
std::span<const char* const> synthetic_sentences();
// One utterance of the corpus: a group of sentences in one voice condition, named
// "GGG-VOICE-RATEwpm-pPITCH" (GGG: the group's index). Voices rotate rates and pitches over the
// groups so every group is heard in every voice without the full product.
struct SyntheticUtterance {
  std::size_t group = 0;
  std::string text;
  speech::TtsOptions tts;
  std::string name;
};
std::vector<SyntheticUtterance> synthetic_utterances(const SyntheticOptions& options);
std::vector<Recording> synthetic_corpus(const face::LipModelConfig& config,
                                        const SyntheticOptions& options);

// Builds a recording from audio, its target track and (optionally) a phoneme timeline.
Recording make_recording(std::string name, const audio::AudioBuffer& audio,
                         const face::FaceTrack& target, const speech::SpeechTrack* phonemes,
                         const face::LipModelConfig& config);

struct Split {
  std::vector<Recording> train, validation;
};
// The split is by source: a recording and its speed-perturbed copies stay together, and copies of
// a validation recording are dropped (validation is on real speed only). Named sources go to
// validation; else a seeded shuffle of the sources puts `fraction` of them there (at least one when
// there are two or more).
Split split_by_recording(std::vector<Recording> recordings, const std::vector<std::string>& names,
                         double fraction, std::uint64_t seed);

struct TrainOptions {
  std::uint64_t seed = 1;
  int max_steps = 6000;          // [1, 10^7]
  double max_minutes = 25.0;     // wall-clock budget; (0, 600]
  int batch_size = 16;           // [1, 4096]
  int window_frames = 60;        // training window (2 s at 30 fps); [8, 10000]
  double learning_rate = 2e-3;   // Adam, cosine-decayed to 5% over max_steps
  double motion_weight = 1.0;    // weight of eq. 1's motion (velocity) term; [0, 100]
  // Weight of a correlation term: 1 - Pearson r of each channel over the batch, averaged over the
  // channels that move in it. Scale-free, so channels that move little (lip rolls, stretches)
  // are fitted in shape and not only left at their mean; [0, 100].
  double correlation_weight = 0.3;
  double phoneme_dropout = 0.5;  // chance a window loses its phonemes (audio-only); [0, 1]
  double audio_dropout = 0.1;    // chance a window with phonemes loses its audio; [0, 1]
  double input_noise = 0.1;      // Gaussian noise on the normalised audio features; [0, 10]
  double dropout = 0.1;          // on the transformer blocks' residual branches; [0, 0.9]
  int eval_every = 100;          // steps between validation passes; [1, 10^6]
  int patience = 10;             // validation passes without improvement before stopping; [1, 10^6]
  // torch intra-op threads; [1, 256]. 1 by default: on 2 shared cores a second thread spin-waits
  // (OpenMP) and made steps 3x slower.
  int threads = 1;
  bool verbose = false;  // log each validation pass
};

struct TrainReport {
  int steps = 0;
  int best_step = 0;
  double best_validation_loss = 0.0;
  double seconds = 0.0;
  bool stopped_early = false;
};

// Trains from `config` (outputs, sizes) with normalisation statistics from `train`; returns the
// weights of the best validation pass (the last step when `validation` is empty).
face::LipModelWeights train_lip_model(const std::vector<Recording>& train,
                                      const std::vector<Recording>& validation,
                                      const face::LipModelConfig& config,
                                      const TrainOptions& options, TrainReport* report = nullptr);

// The same network in libtorch (float32), for the parity test against face::LipModel::run.
std::vector<float> torch_lip_forward(const face::LipModelWeights& weights,
                                     const face::LipInputs& inputs);

}  // namespace orate::train
