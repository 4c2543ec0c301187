// The learned lip model's runtime: the weights format (round trip, refusals with clear messages),
// the network's properties (outputs in range, bounded lookahead), and the committed default
// weights on synthetic speech (closure after correction, rest pose in silence).
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <random>

#include "orate/core/error.hpp"
#include "orate/face/articulation.hpp"
#include "orate/face/lip_metrics.hpp"
#include "orate/face/lip_model.hpp"
#include "orate/speech/tts.hpp"
#include "random_weights.hpp"
#include "test_data.hpp"

using namespace orate;
using namespace orate::face;

namespace {

// A small network with random weights (scaled like an initialised one).
LipModelWeights random_weights(std::uint64_t seed) {
  LipModelWeights w;
  auto& c = w.config;
  c.model_dim = 16;
  c.heads = 2;
  c.layers = 2;
  c.ffn_dim = 24;
  c.phoneme_dim = 4;
  c.past_frames = 5;
  c.future_frames = 3;
  c.outputs = lip_model_default_outputs();
  c.description = "random test weights";
  std::mt19937_64 rng(seed);
  w.audio_mean.assign(static_cast<std::size_t>(c.audio_dim()), 1.0f);
  w.audio_stddev.assign(static_cast<std::size_t>(c.audio_dim()), 2.0f);
  w.tensors = test::random_tensors(lip_model_tensor_shapes(c), rng);
  return w;
}

LipInputs random_inputs(const LipModelConfig& c, int frames, std::uint64_t seed) {
  std::mt19937_64 rng(seed);
  std::uniform_int_distribution<int> phoneme(0, lip_model_phoneme_count() - 1);
  LipInputs in;
  in.frame_count = frames;
  in.audio = test::random_features(static_cast<std::size_t>(frames * c.audio_dim()), rng);
  for (int i = 0; i < frames; ++i) in.phonemes.push_back(phoneme(rng));
  return in;
}

std::string error_of(const std::string& bytes) {
  try {
    parse_lip_model(bytes, "model.olip");
  } catch (const Error& e) {
    return e.what();
  }
  return "";
}

std::filesystem::path default_weights() {
  return std::filesystem::path(ORATE_SOURCE_DIR) / "assets/models/lips.olip";
}

}  // namespace

TEST(LipModelFormat, RoundTripKeepsEverything) {
  auto w = random_weights(1);
  auto back = parse_lip_model(serialize_lip_model(w), "mem");
  EXPECT_EQ(back.config.description, w.config.description);
  EXPECT_EQ(back.config.outputs, w.config.outputs);
  EXPECT_EQ(back.config.past_frames, 5);
  ASSERT_EQ(back.tensors.size(), w.tensors.size());
  for (std::size_t i = 0; i < w.tensors.size(); ++i) {
    EXPECT_EQ(back.tensors[i].name, w.tensors[i].name);
    EXPECT_EQ(back.tensors[i].data, w.tensors[i].data);
  }
  auto in = random_inputs(w.config, 40, 2);
  EXPECT_EQ(LipModel(back).run(in), LipModel(w).run(in));
}

TEST(LipModelFormat, RefusesAnotherVersion) {
  auto bytes = serialize_lip_model(random_weights(1));
  bytes[8] = 7;  // the u32 version after the 8-byte tag
  EXPECT_EQ(error_of(bytes),
            "model.olip: lip model format version 7, this orate reads version 1 (retrain or "
            "re-export it with this orate's `orate train face`)");
}

TEST(LipModelFormat, RefusesTruncatedFiles) {
  auto bytes = serialize_lip_model(random_weights(1));
  for (std::size_t keep : {std::size_t{4}, std::size_t{12}, bytes.size() / 2, bytes.size() - 1}) {
    auto message = error_of(bytes.substr(0, keep));
    EXPECT_FALSE(message.empty()) << keep;
    EXPECT_TRUE(message.find("truncated") != std::string::npos ||
                message.find("not an orate lip model") != std::string::npos)
        << message;
  }
  EXPECT_NE(error_of(bytes.substr(0, bytes.size() / 2)).find("truncated lip model weights"),
            std::string::npos);
}

TEST(LipModelFormat, RefusesOtherFilesAndBadTensors) {
  EXPECT_EQ(error_of("RIFF....WAVEfmt "), "model.olip: not an orate lip model (no ORLIPMDL tag)");
  auto w = random_weights(1);
  w.tensors[1].shape = {3, 3};
  EXPECT_THROW(serialize_lip_model(w), Error);
  auto v = random_weights(1);
  v.tensors.pop_back();
  try {
    check_lip_model(v, "x.olip");
    FAIL();
  } catch (const Error& e) {
    EXPECT_STREQ(e.what(), "x.olip: lip model has 32 tensors (this configuration needs 33)");
  }
  EXPECT_THROW(read_lip_model("/nonexistent/lips.olip"), Error);
}

TEST(LipModel, OutputsAreWeightsInRange) {
  LipModel model(random_weights(3));
  auto in = random_inputs(model.config(), 50, 4);
  auto out = model.run(in);
  ASSERT_EQ(out.size(), 50 * model.config().outputs.size());
  for (float v : out) {
    EXPECT_GE(v, 0.0f);
    EXPECT_LE(v, 1.0f);
  }
  in.phonemes.pop_back();
  EXPECT_THROW(model.run(in), Error);
}

// Streaming: frame t depends on no input later than t + lookahead_frames (layers x future).
TEST(LipModel, LookaheadIsBounded) {
  LipModel model(random_weights(5));
  const auto& c = model.config();
  EXPECT_EQ(c.lookahead_frames(), 6);
  auto in = random_inputs(c, 60, 6);
  auto base = model.run(in);
  const int changed = 40;
  auto later = in;
  for (int k = 0; k < c.audio_dim(); ++k)
    later.audio[static_cast<std::size_t>(changed * c.audio_dim() + k)] += 5.0f;
  later.phonemes[changed] = 1;
  auto out = model.run(later);
  const auto channels = c.outputs.size();
  for (int t = 0; t < 60; ++t) {
    float diff = 0;
    for (std::size_t k = 0; k < channels; ++k)
      diff = std::max(diff, std::abs(out[t * channels + k] - base[t * channels + k]));
    if (t < changed - c.lookahead_frames()) {
      EXPECT_EQ(diff, 0.0f) << "frame " << t;
    }
    if (t == changed) {
      EXPECT_GT(diff, 0.0f);
    }
  }
}

TEST(LipModel, RefusesSpeechWithoutAudio) {
  LipModel model(random_weights(3));
  speech::SpeechTrack empty;
  try {
    model.animate(empty, {});
    FAIL();
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("the speech has no audio"), std::string::npos);
  }
}

TEST(DefaultLipModel, LoadsAndNamesWhatItWasTrainedOn) {
  auto model = LipModel::load(default_weights());
  EXPECT_NE(model.config().description.find("trained by orate train face"), std::string::npos);
  EXPECT_LE(model.config().lookahead_seconds(), 0.5);
  EXPECT_LE(std::filesystem::file_size(default_weights()), 4u * 1024 * 1024);
}

TEST(DefaultLipModel, ClosesOnBilabialsAfterCorrectionAndRestsInSilence) {
  auto model = LipModel::load(default_weights());
  auto speech = speech::synthesize("Bob bought a big map, maybe more pumps.", {});
  auto lips = model.animate(speech, {});
  ASSERT_GT(lips.frame_count, 30);
  auto fixed = correct_articulation(lips, speech, {});
  auto closure = bilabial_closure(fixed, speech);
  EXPECT_GE(closure.total, 8);
  EXPECT_GE(closure.rate(), 0.95);
  // The jaw opens during speech.
  float widest = 0;
  for (int i = 0; i < lips.frame_count; ++i)
    widest = std::max(widest, lips.at(i, BlendShape::jawOpen));
  EXPECT_GT(widest, 0.2f);

  // Audio with no speech: two seconds of silence give a mouth near rest.
  speech::SpeechTrack silence;
  silence.audio.samples.assign(2 * silence.audio.sample_rate, 0.0f);
  auto still = model.animate(silence, {});
  ASSERT_GT(still.frame_count, 50);
  for (int i = 0; i < still.frame_count; ++i)
    EXPECT_LT(still.at(i, BlendShape::jawOpen), 0.1f) << i;
}
