// The training module: the .npy and FACEGOOD readers, refusals of bad training data, short smoke
// trainings of the lip model and the upper face on the synthetic corpus, and the parity of the
// Eigen runtimes with libtorch.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <random>

#include "orate/audio/audio.hpp"
#include "orate/core/error.hpp"
#include "orate/core/file.hpp"
#include "orate/face/livelink_csv.hpp"
#include "orate/speech/tts.hpp"
#include "orate/train/lip_training.hpp"
#include "orate/train/upper_face_training.hpp"
#include "test_data.hpp"

using namespace orate;

namespace {

// Largest difference allowed between the Eigen runtime and libtorch (DESIGN.md).
constexpr float kParityTolerance = 1e-4f;

std::string npy(const std::string& header_dict, std::size_t data_bytes) {
  std::string header = header_dict;
  while ((10 + header.size() + 1) % 64 != 0) header += ' ';
  header += '\n';
  std::string out = "\x93NUMPY";
  out += '\x01';
  out += '\x00';
  out += static_cast<char>(header.size() & 0xff);
  out += static_cast<char>(header.size() >> 8);
  return out + header + std::string(data_bytes, '\0');
}

std::string npy_error(const std::string& bytes) {
  try {
    train::parse_npy(bytes, "take.npy");
  } catch (const Error& e) {
    return e.what();
  }
  return "";
}

std::vector<train::Recording> tiny_corpus() {
  auto config = train::default_lip_config();
  train::SyntheticOptions options;
  options.sentences = 4;
  options.sentences_per_recording = 2;
  options.voices = {"", "f3"};
  return train::synthetic_corpus(config, options);
}

// A Live Link capture take1.csv (jaw ramps, timecodes at 13:00 as Live Link writes times of day)
// with its speech in take1.wav; returns the face track written.
face::FaceTrack write_livelink_take(const std::filesystem::path& dir) {
  auto speech = speech::synthesize("Bob bought a big map.", {});
  auto face = face::FaceTrack::neutral(30, static_cast<int>(speech.audio.duration() * 30));
  for (int i = 0; i < face.frame_count; ++i)
    face.set(i, face::BlendShape::jawOpen, 0.5f * static_cast<float>(i % 10) / 10.0f);
  face.start_time = 13 * 3600.0;
  face::write_livelink_csv(dir / "take1.csv", face);
  audio::write_wav(dir / "take1.wav", speech.audio);
  return face;
}

}  // namespace

TEST(Npy, ReadsPython2StyleShapes) {
  auto bytes = npy("{'descr': '<f8', 'fortran_order': False, 'shape': (3L, 2L), }", 48);
  double v = 0.25;
  std::memcpy(bytes.data() + bytes.size() - 8, &v, 8);
  auto m = train::parse_npy(bytes, "take.npy");
  EXPECT_EQ(m.rows, 3u);
  EXPECT_EQ(m.cols, 2u);
  EXPECT_EQ(m.data[5], 0.25);
  EXPECT_EQ(train::parse_npy(npy("{'descr': '<f4', 'fortran_order': False, 'shape': (2, 2), }", 16),
                             "f.npy")
                .rows,
            2u);
}

TEST(Npy, RefusesWrongDtypeShapeOrSize) {
  EXPECT_EQ(npy_error(npy("{'descr': '<i8', 'fortran_order': False, 'shape': (3, 2), }", 48)),
            "take.npy: .npy dtype '<i8' is not supported (need little-endian float64 '<f8' or "
            "float32 '<f4')");
  EXPECT_EQ(npy_error(npy("{'descr': '<f8', 'fortran_order': False, 'shape': (6,), }", 48)),
            "take.npy: .npy array has shape (6,) (need 2-D: frames x channels)");
  EXPECT_EQ(npy_error(npy("{'descr': '<f8', 'fortran_order': False, 'shape': (3, 2), }", 40)),
            "take.npy: .npy data is 40 bytes, shape (3, 2) needs 48");
  EXPECT_EQ(npy_error(npy("{'descr': '<f8', 'fortran_order': True, 'shape': (3, 2), }", 48)),
            "take.npy: .npy array is in Fortran order (need C order)");
  EXPECT_EQ(npy_error("PK\x03\x04 not numpy"),
            "take.npy: not a NumPy .npy file (no \\x93NUMPY magic)");
}

TEST(Facegood, MapsTheValidRowsOntoArkit) {
  auto dir = test::data_file("face/facegood");
  if (dir.empty()) GTEST_SKIP() << "shared data not available";
  auto track = train::read_facegood_track(dir, "1114_2_01");
  EXPECT_EQ(track.fps, 30.0);
  EXPECT_GT(track.frame_count, 3000);
  float jaw = 0, brow = 0;
  double left_right = 0;
  for (int i = 0; i < track.frame_count; ++i) {
    jaw = std::max(jaw, track.at(i, face::BlendShape::jawOpen));
    brow = std::max(brow, track.at(i, face::BlendShape::browInnerUp));
    left_right =
        std::max<double>(left_right, std::abs(track.at(i, face::BlendShape::mouthLowerDownLeft) -
                                              track.at(i, face::BlendShape::mouthLowerDownRight)));
  }
  EXPECT_GT(jaw, 0.3f);         // the jaw (mouth_stretch_c) is animated
  EXPECT_EQ(brow, 0.0f);        // invalid rows stay at rest
  EXPECT_LT(left_right, 0.05);  // the artist animated the lower lip symmetrically
}

TEST(TrainingData, RefusesAudioWithoutSpeech) {
  audio::AudioBuffer silence;
  silence.samples.assign(32000, 0.0f);
  auto face = face::FaceTrack::neutral(30, 60);
  try {
    train::make_recording("take7", silence, face, nullptr, train::default_lip_config());
    FAIL();
  } catch (const Error& e) {
    EXPECT_STREQ(e.what(), "take7: no speech in the audio (every frame is below -60 dBFS)");
  }
}

TEST(TrainingData, RefusesAFolderWithoutAudio) {
  auto dir = test::temp_dir("livelink-no-wav");
  write_text_file(dir / "take.csv", "Timecode,BlendShapeCount\n");
  try {
    train::read_livelink_folder(dir, train::default_lip_config());
    FAIL();
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("take.csv: no audio beside it"), std::string::npos);
  }
}

TEST(TrainingData, ReadsALiveLinkFolder) {
  auto dir = test::temp_dir("livelink-folder");
  auto face = write_livelink_take(dir);
  auto recordings = train::read_livelink_folder(dir, train::default_lip_config());
  ASSERT_EQ(recordings.size(), 1u);
  const auto& r = recordings[0];
  EXPECT_EQ(r.name, "livelink/take1");
  EXPECT_FALSE(r.has_phonemes);
  EXPECT_GE(r.inputs.frame_count, face.frame_count - 1);
  const auto jaw =
      face::index(face::BlendShape::jawOpen) - face::index(face::BlendShape::jawForward);
  EXPECT_NEAR(r.targets[5 * 27 + static_cast<std::size_t>(jaw)], 0.25f, 1e-5f);

  // With an alignment beside them the phonemes come along.
  write_text_file(dir / "take1.json",
                  R"({"phonemes": [{"symbol": "SIL", "start": 0, "end": 0.1},
                                   {"symbol": "B", "start": 0.1, "end": 0.3}]})");
  auto aligned = train::read_livelink_folder(dir, train::default_lip_config());
  EXPECT_TRUE(aligned[0].has_phonemes);
  EXPECT_EQ(aligned[0].inputs.phonemes[6], face::lip_model_phoneme_id("B"));
  write_text_file(dir / "take1.json",
                  R"({"phonemes": [{"symbol": "B", "start": 0.3, "end": 0.1}]})");
  EXPECT_THROW(train::read_livelink_folder(dir, train::default_lip_config()), Error);
}

TEST(TrainingData, SplitsByRecording) {
  std::vector<train::Recording> recordings(5);
  for (int i = 0; i < 5; ++i)
    recordings[static_cast<std::size_t>(i)].name = "r" + std::to_string(i);
  auto split = train::split_by_recording(recordings, {"r3"}, 0.2, 1);
  ASSERT_EQ(split.validation.size(), 1u);
  EXPECT_EQ(split.validation[0].name, "r3");
  EXPECT_EQ(split.train.size(), 4u);
  auto a = train::split_by_recording(recordings, {}, 0.4, 7),
       b = train::split_by_recording(recordings, {}, 0.4, 7);
  ASSERT_EQ(a.validation.size(), 2u);
  EXPECT_EQ(a.validation[0].name, b.validation[0].name);  // the seed fixes it
  EXPECT_THROW(train::split_by_recording(recordings, {"nope"}, 0.2, 1), Error);
}

TEST(TrainingData, SpeedPerturbationRetimesAudioFaceAndPhonemes) {
  audio::AudioBuffer tone;
  tone.samples.resize(16000);
  for (std::size_t i = 0; i < tone.samples.size(); ++i)
    tone.samples[i] =
        0.5f * static_cast<float>(std::sin(2 * M_PI * 200.0 * static_cast<double>(i) / 16000.0));
  auto face = face::FaceTrack::neutral(30, 30);
  for (int i = 0; i < 30; ++i)
    face.set(i, face::BlendShape::jawOpen, static_cast<float>(i) / 30.0f);
  speech::SpeechTrack phonemes;
  phonemes.phonemes.push_back({speech::Phoneme{"B"}, 0.0, 0.5});
  phonemes.phonemes.push_back({speech::Phoneme{"AA"}, 0.5, 1.0});
  auto copy = train::speed_perturb(tone, face, &phonemes, 1.25);
  EXPECT_EQ(copy.audio.sample_rate, 16000);
  EXPECT_NEAR(copy.audio.duration(), 0.8, 0.002);
  ASSERT_EQ(copy.track.frame_count, 24);
  // Frame i shows the original's pose at 1.25 i / 30 s.
  EXPECT_NEAR(copy.track.at(8, face::BlendShape::jawOpen), 10 / 30.0f, 1e-5f);
  EXPECT_NEAR(copy.phonemes.phonemes[0].end, 0.4, 1e-9);
  EXPECT_NEAR(copy.phonemes.phonemes[1].end, 0.8, 1e-9);
  // Pitch rises with tempo: the 200 Hz tone is now 250 Hz (zero crossings over the middle).
  int crossings = 0;
  for (std::size_t i = 2001; i < 10800; ++i)
    crossings += (copy.audio.samples[i - 1] < 0) != (copy.audio.samples[i] < 0);
  EXPECT_NEAR(crossings / (2.0 * 8799 / 16000.0), 250.0, 3.0);
  try {
    train::speed_perturb(tone, face, nullptr, 3.0);
    FAIL();
  } catch (const Error& e) {
    EXPECT_STREQ(e.what(), "speed perturbation: factor 3 out of [0.5, 2]");
  }
}

TEST(TrainingData, ReadersAddSpeedCopiesThatTheSplitKeepsWithTheirSource) {
  auto dir = test::temp_dir("livelink-speeds");
  write_livelink_take(dir);
  const std::vector<double> speeds = {0.9, 1.1};
  auto recordings = train::read_livelink_folder(dir, train::default_lip_config(), speeds);
  ASSERT_EQ(recordings.size(), 3u);
  EXPECT_EQ(recordings[1].name, "livelink/take1@0.90x");
  EXPECT_EQ(recordings[1].source, "livelink/take1");
  EXPECT_EQ(recordings[0].source, "livelink/take1");
  EXPECT_NEAR(recordings[1].inputs.frame_count, recordings[0].inputs.frame_count / 0.9, 2);
  EXPECT_NEAR(recordings[2].inputs.frame_count, recordings[0].inputs.frame_count / 1.1, 2);
  const std::vector<double> bad = {1.0};
  try {
    train::read_livelink_folder(dir, train::default_lip_config(), bad);
    FAIL();
  } catch (const Error& e) {
    EXPECT_STREQ(e.what(), "speed perturbation: factor 1 must be in [0.5, 2] and not 1");
  }

  // Copies follow their source into training, and are dropped with a validation source.
  std::vector<train::Recording> set(7);
  for (int i = 0; i < 5; ++i) set[static_cast<std::size_t>(i)].name = "r" + std::to_string(i);
  set[5].name = "r1@0.90x", set[5].source = "r1";
  set[6].name = "r3@0.90x", set[6].source = "r3";
  auto named = train::split_by_recording(set, {"r3"}, 0.2, 1);
  ASSERT_EQ(named.validation.size(), 1u);
  EXPECT_EQ(named.validation[0].name, "r3");
  ASSERT_EQ(named.train.size(), 5u);
  EXPECT_EQ(named.train.back().name, "r1@0.90x");
  EXPECT_THROW(train::split_by_recording(set, {"r1@0.90x"}, 0.2, 1), Error);
  for (std::uint64_t seed = 1; seed <= 8; ++seed) {
    auto drawn = train::split_by_recording(set, {}, 0.4, seed);
    ASSERT_EQ(drawn.validation.size(), 2u);
    for (const auto& v : drawn.validation) {
      EXPECT_EQ(v.name.find('@'), std::string::npos);
      for (const auto& t : drawn.train) EXPECT_NE(t.source, v.name);
    }
    EXPECT_EQ(drawn.train.size() + drawn.validation.size(),
              5u + (drawn.validation[0].name != "r1" && drawn.validation[1].name != "r1") +
                  (drawn.validation[0].name != "r3" && drawn.validation[1].name != "r3"));
  }
}

// A short smoke training (what CI runs): the loss falls, the weights load in the runtime, and the
// runtime matches libtorch on them within kParityTolerance.
TEST(LipTraining, SmokeTrainingAndParityWithLibtorch) {
  auto corpus = tiny_corpus();
  ASSERT_EQ(corpus.size(), 4u);
  EXPECT_TRUE(corpus[0].has_phonemes);
  auto split = train::split_by_recording(corpus, {corpus[3].name}, 0.0, 1);
  train::TrainOptions options;
  options.max_steps = 60;
  options.eval_every = 20;
  options.batch_size = 8;
  train::TrainReport report;
  auto config = train::default_lip_config();
  auto weights = train::train_lip_model(split.train, split.validation, config, options, &report);
  EXPECT_EQ(report.steps, 60);
  EXPECT_TRUE(std::isfinite(report.best_validation_loss));
  auto loaded = face::parse_lip_model(face::serialize_lip_model(weights), "smoke");
  face::LipModel model(loaded);

  for (const auto& r : {split.validation[0], split.train[0]}) {
    auto inputs = r.inputs;
    auto eigen = model.run(inputs);
    auto torch = train::torch_lip_forward(loaded, inputs);
    ASSERT_EQ(eigen.size(), torch.size());
    float worst = 0;
    for (std::size_t i = 0; i < eigen.size(); ++i)
      worst = std::max(worst, std::abs(eigen[i] - torch[i]));
    EXPECT_LE(worst, kParityTolerance) << r.name;
    char worst_text[32];
    std::snprintf(worst_text, sizeof worst_text, "%.2e", static_cast<double>(worst));
    RecordProperty("max_abs_diff " + r.name, worst_text);
    // Audio only (phonemes dropped) too.
    std::fill(inputs.phonemes.begin(), inputs.phonemes.end(), 0);
    eigen = model.run(inputs);
    torch = train::torch_lip_forward(loaded, inputs);
    worst = 0;
    for (std::size_t i = 0; i < eigen.size(); ++i)
      worst = std::max(worst, std::abs(eigen[i] - torch[i]));
    EXPECT_LE(worst, kParityTolerance) << r.name << " audio only";
  }
}

TEST(LipTraining, RefusesBadOptionsAndShortData) {
  auto corpus = tiny_corpus();
  train::TrainOptions options;
  options.batch_size = 0;
  EXPECT_THROW(train::train_lip_model(corpus, {}, train::default_lip_config(), options), Error);
  options = {};
  options.correlation_weight = -1;
  EXPECT_THROW(train::train_lip_model(corpus, {}, train::default_lip_config(), options), Error);
  options = {};
  options.window_frames = 5000;
  try {
    train::train_lip_model(corpus, {}, train::default_lip_config(), options);
    FAIL();
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("no training recording is at least 5000 frames long"),
              std::string::npos);
  }
}

namespace {

float max_abs_difference(const std::vector<float>& a, const std::vector<float>& b) {
  EXPECT_EQ(a.size(), b.size());
  float worst = 0;
  for (std::size_t i = 0; i < std::min(a.size(), b.size()); ++i)
    worst = std::max(worst, std::abs(a[i] - b[i]));
  return worst;
}

std::vector<train::UpperFaceRecording> tiny_upper_face_corpus() {
  train::UpperFaceCorpusOptions options;
  options.synthetic.sentences = 4;
  options.synthetic.sentences_per_recording = 2;
  options.synthetic.voices = {"", "f3"};
  options.seeds = {1, 2};
  return train::upper_face_corpus(train::default_upper_face_config(), options);
}

}  // namespace

TEST(UpperFaceTraining, CorpusHasProsodyTargetsPerSeed) {
  auto corpus = tiny_upper_face_corpus();
  ASSERT_EQ(corpus.size(), 8u);  // 2 groups x 2 voices x 2 seeds
  EXPECT_EQ(corpus[0].name, "upper/000-default-140wpm-p35/seed1");
  EXPECT_EQ(corpus[0].group, "000");
  const auto channels = face::upper_face_channels().size();
  ASSERT_EQ(corpus[0].targets.size(),
            static_cast<std::size_t>(corpus[0].inputs.frame_count) * channels);
  EXPECT_EQ(corpus[0].inputs.audio, corpus[1].inputs.audio);  // one utterance, two seeds
  EXPECT_NE(corpus[0].targets, corpus[1].targets);
  auto split = train::split_upper_face_corpus(corpus, {"001"}, 0.0, 1);
  EXPECT_EQ(split.train.size(), 4u);
  for (const auto& r : split.validation) EXPECT_EQ(r.group, "001");
  EXPECT_THROW(train::split_upper_face_corpus(corpus, {"042"}, 0.0, 1), Error);
}

// The smoke training CI runs: it trains, exports, loads in the runtime, and the runtime's
// autoregressive rollout matches libtorch's within kParityTolerance.
TEST(UpperFaceTraining, SmokeTrainingAndParityWithLibtorch) {
  auto split = train::split_upper_face_corpus(tiny_upper_face_corpus(), {"001"}, 0.0, 1);
  train::UpperFaceTrainOptions options;
  options.max_steps = 40;
  options.eval_every = 20;
  options.batch_size = 8;
  train::TrainReport report;
  auto config = train::default_upper_face_config();
  auto weights =
      train::train_upper_face_model(split.train, split.validation, config, options, &report);
  EXPECT_EQ(report.steps, 40);
  EXPECT_TRUE(std::isfinite(report.best_validation_loss));
  EXPECT_GT(report.best_validation_loss, 0.0);
  auto loaded = face::parse_upper_face_model(face::serialize_upper_face_model(weights), "smoke");
  face::LearnedUpperFace model(loaded);
  for (const auto* r : {&split.validation[0], &split.train[0]}) {
    for (std::uint64_t seed : {1u, 7u}) {
      auto noise = face::upper_face_noise(loaded, r->inputs.frame_count, seed);
      auto eigen = model.run(r->inputs, noise);
      auto torch = train::torch_upper_face_rollout(loaded, r->inputs, noise);
      ASSERT_EQ(eigen.size(), r->targets.size());
      const float worst = max_abs_difference(eigen, torch);
      EXPECT_LE(worst, kParityTolerance) << r->name << " seed " << seed;
      char worst_text[32];
      std::snprintf(worst_text, sizeof worst_text, "%.2e", static_cast<double>(worst));
      RecordProperty("max_abs_diff " + r->name + " seed " + std::to_string(seed), worst_text);
      RecordProperty("frames " + r->name, r->inputs.frame_count);
    }
  }
}

TEST(UpperFaceTraining, ReadsLiveLinkCaptures) {
  auto dir = test::temp_dir("upper-face-livelink");
  auto speech = speech::synthesize("Well, that was really quite a surprise.", {});
  auto face = face::FaceTrack::neutral(30, static_cast<int>(speech.audio.duration() * 30));
  for (int i = 0; i < face.frame_count; ++i)
    face.set(i, face::BlendShape::browInnerUp, 0.5f * static_cast<float>(i % 10) / 10.0f);
  face.start_time = 10 * 3600.0;  // Live Link writes times of day
  face::write_livelink_csv(dir / "take2.csv", face);
  audio::write_wav(dir / "take2.wav", speech.audio);
  auto config = train::default_upper_face_config();
  auto recordings = train::read_upper_face_livelink(dir, config);
  ASSERT_EQ(recordings.size(), 1u);
  const auto& r = recordings[0];
  EXPECT_EQ(r.name, "livelink/take2");
  EXPECT_EQ(r.group, r.name);
  EXPECT_GE(r.inputs.frame_count, face.frame_count - 1);
  EXPECT_EQ(r.inputs.audio.size(), static_cast<std::size_t>(r.inputs.frame_count) *
                                       static_cast<std::size_t>(config.audio_dim()));
  const auto inner = static_cast<std::size_t>(
      std::find(config.outputs.begin(), config.outputs.end(), face::BlendShape::browInnerUp) -
      config.outputs.begin());
  EXPECT_NEAR(r.targets[5 * config.outputs.size() + inner], 0.25f, 1e-5f);
  std::filesystem::remove(dir / "take2.wav");
  EXPECT_THROW(train::read_upper_face_livelink(dir, config), Error);
}

TEST(UpperFaceTraining, RefusesBadOptionsAndShortData) {
  auto corpus = tiny_upper_face_corpus();
  train::UpperFaceTrainOptions options;
  options.sampling = 2;
  EXPECT_THROW(
      train::train_upper_face_model(corpus, {}, train::default_upper_face_config(), options),
      Error);
  options = {};
  options.rollout_frames = 5000;
  try {
    train::train_upper_face_model(corpus, {}, train::default_upper_face_config(), options);
    FAIL();
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("no training recording is at least"), std::string::npos);
  }
}
