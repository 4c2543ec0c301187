// The learned upper face's runtime: the weights format (round trip, refusals naming the file),
// the rollout's properties (weights in [0, 1], only upper-face channels, seeds, bounded
// lookahead), the SSIM of the loss and the evaluation, and the committed default weights.
#include <gtest/gtest.h>

#include <cmath>
#include <cstring>
#include <filesystem>
#include <random>

#include "orate/core/error.hpp"
#include "orate/face/upper_face_model.hpp"
#include "orate/speech/tts.hpp"
#include "random_weights.hpp"

using namespace orate;
using namespace orate::face;

namespace {

// A small network with random weights (scaled like an initialised one).
UpperFaceModelWeights random_weights(std::uint64_t seed) {
  UpperFaceModelWeights w;
  auto& c = w.config;
  c.model_dim = 16;
  c.heads = 2;
  c.ffn_dim = 24;
  c.encoder_layers = 1;
  c.encoder_past = 4;
  c.encoder_future = 2;
  c.decoder_layers = 2;
  c.history_frames = 4;
  c.chunk_frames = 3;
  c.cross_past = 3;
  c.cross_future = 2;
  const auto channels = upper_face_channels();
  c.outputs.assign(channels.begin(), channels.end());
  c.description = "random test weights";
  std::mt19937_64 rng(seed);
  w.audio_mean.assign(static_cast<std::size_t>(c.audio_dim()), 1.0f);
  w.audio_stddev.assign(static_cast<std::size_t>(c.audio_dim()), 2.0f);
  w.pose_mean.assign(c.outputs.size(), 0.1f);
  w.pose_stddev.assign(c.outputs.size(), 0.05f);
  w.tensors = test::random_tensors(upper_face_model_tensor_shapes(c), rng);
  return w;
}

UpperFaceInputs random_inputs(const UpperFaceModelConfig& c, int frames, std::uint64_t seed) {
  std::mt19937_64 rng(seed);
  UpperFaceInputs in;
  in.frame_count = frames;
  in.audio = test::random_features(static_cast<std::size_t>(frames * c.audio_dim()), rng);
  return in;
}

std::string error_of(const std::string& bytes) {
  try {
    parse_upper_face_model(bytes, "upper.oupf");
  } catch (const Error& e) {
    return e.what();
  }
  return "";
}

std::filesystem::path default_weights() {
  return std::filesystem::path(ORATE_SOURCE_DIR) / "assets/models/upper_face.oupf";
}

}  // namespace

TEST(UpperFaceModelFormat, RoundTripKeepsEverything) {
  auto w = random_weights(1);
  auto back = parse_upper_face_model(serialize_upper_face_model(w), "mem");
  EXPECT_EQ(back.config.description, w.config.description);
  EXPECT_EQ(back.config.outputs, w.config.outputs);
  EXPECT_EQ(back.config.chunk_frames, 3);
  EXPECT_EQ(back.config.history_noise, w.config.history_noise);
  EXPECT_EQ(back.pose_mean, w.pose_mean);
  EXPECT_EQ(back.pose_stddev, w.pose_stddev);
  ASSERT_EQ(back.tensors.size(), w.tensors.size());
  for (std::size_t i = 0; i < w.tensors.size(); ++i) {
    EXPECT_EQ(back.tensors[i].name, w.tensors[i].name);
    EXPECT_EQ(back.tensors[i].data, w.tensors[i].data);
  }
  auto in = random_inputs(w.config, 20, 2);
  auto noise = upper_face_noise(w, 20, 5);
  EXPECT_EQ(LearnedUpperFace(back).run(in, noise), LearnedUpperFace(w).run(in, noise));
}

TEST(UpperFaceModelFormat, RefusesAnotherVersionNamingTheFile) {
  auto bytes = serialize_upper_face_model(random_weights(1));
  std::uint32_t version = 2;
  std::memcpy(bytes.data() + 8, &version, 4);
  EXPECT_EQ(error_of(bytes),
            "upper.oupf: upper-face model format version 2, this orate reads version 1 (retrain "
            "or re-export it with this orate's `orate train upper-face`)");
}

TEST(UpperFaceModelFormat, RefusesOtherFilesAndTruncation) {
  EXPECT_EQ(error_of("ORLIPMDL\x01\x00\x00\x00"),
            "upper.oupf: not an orate upper-face model (no ORUPFMDL tag)");
  auto bytes = serialize_upper_face_model(random_weights(1));
  EXPECT_EQ(error_of(bytes.substr(0, bytes.size() / 2))
                .find("upper.oupf: truncated upper-face "
                      "model weights"),
            0u);
  EXPECT_EQ(error_of(bytes + "xx"),
            "upper.oupf: 2 unexpected bytes after the upper-face model weights");
  // Every cut inside the body is caught (as truncation or a size mismatch), never a crash.
  for (std::size_t keep : {std::size_t{10}, std::size_t{15}, std::size_t{100}, bytes.size() - 1}) {
    auto message = error_of(bytes.substr(0, keep));
    EXPECT_EQ(message.find("upper.oupf: "), 0u) << keep;
    EXPECT_NE(message.find("truncated"), std::string::npos) << keep << ": " << message;
  }
  try {
    read_upper_face_model("/nonexistent/upper.oupf");
    FAIL();
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("/nonexistent/upper.oupf"), std::string::npos);
  }
}

TEST(UpperFaceModelFormat, RefusesWrongTensorNamesAndShapes) {
  auto w = random_weights(1);
  auto bytes = serialize_upper_face_model(w);
  // A file whose first tensor has another name (same length, so the layout stays valid).
  auto renamed = bytes;
  renamed.replace(renamed.find("audio_input.weight"), 18, "audio_inpux.weight");
  EXPECT_EQ(error_of(renamed),
            "upper.oupf: upper-face model tensor 0 is 'audio_inpux.weight' (expected "
            "'audio_input.weight')");
  // A file whose tensor was written with another shape.
  auto reshaped = w;
  auto& t = reshaped.tensors[1];
  t.shape = {t.shape[0] / 2, 2};
  EXPECT_THROW(serialize_upper_face_model(reshaped), Error);
  // audio_input.bias is [16]: rewrite its rank-1 shape field 16 as 8 and drop 8 floats.
  const std::string name = "audio_input.bias";
  auto at = bytes.find(name);
  ASSERT_NE(at, std::string::npos);
  const auto shape_at = at + name.size() + 4;  // after the rank
  std::int32_t dim = 8;
  std::memcpy(bytes.data() + shape_at, &dim, 4);
  std::uint32_t count = 8;
  std::memcpy(bytes.data() + shape_at + 4, &count, 4);
  bytes.erase(shape_at + 8 + 8 * 4, 8 * 4);
  std::uint32_t size = static_cast<std::uint32_t>(bytes.size() - 16);
  std::memcpy(bytes.data() + 12, &size, 4);
  EXPECT_EQ(error_of(bytes),
            "upper.oupf: upper-face model tensor 'audio_input.bias' has the wrong shape");
  // A missing tensor.
  auto fewer = w;
  fewer.tensors.pop_back();
  try {
    LearnedUpperFace model(fewer);
    FAIL();
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("tensors (this configuration needs"), std::string::npos);
  }
  // An output that is not an upper-face channel.
  auto mouth = w;
  mouth.config.outputs[0] = BlendShape::jawOpen;
  EXPECT_THROW(LearnedUpperFace model(mouth), Error);
}

TEST(LearnedUpperFace, OutputsInRangeAndSeedsMatter) {
  LearnedUpperFace model(random_weights(3));
  const auto& c = model.config();
  auto in = random_inputs(c, 50, 4);
  auto a = model.run(in, upper_face_noise(model.weights(), 50, 1));
  auto a2 = model.run(in, upper_face_noise(model.weights(), 50, 1));
  auto b = model.run(in, upper_face_noise(model.weights(), 50, 2));
  ASSERT_EQ(a.size(), 50 * c.outputs.size());
  for (float v : a) {
    EXPECT_GE(v, 0.0f);
    EXPECT_LE(v, 1.0f);
  }
  EXPECT_EQ(a, a2);
  EXPECT_NE(a, b);
  in.audio.pop_back();
  EXPECT_THROW(model.run(in, upper_face_noise(model.weights(), 50, 1)), Error);
}

TEST(LearnedUpperFace, LookaheadIsBounded) {
  LearnedUpperFace model(random_weights(5));
  const auto& c = model.config();
  const int frames = 40, changed = 30;
  auto in = random_inputs(c, frames, 6);
  auto noise = upper_face_noise(model.weights(), frames, 1);
  auto before = model.run(in, noise);
  for (int k = 0; k < c.audio_dim(); ++k)
    in.audio[static_cast<std::size_t>(changed * c.audio_dim() + k)] += 3.0f;
  auto after = model.run(in, noise);
  const auto channels = c.outputs.size();
  for (int t = 0; t < frames; ++t) {
    float diff = 0;
    for (std::size_t k = 0; k < channels; ++k)
      diff = std::max(diff, std::abs(before[t * channels + k] - after[t * channels + k]));
    if (t < changed - c.lookahead_frames()) {
      EXPECT_EQ(diff, 0.0f) << "frame " << t;
    } else if (t == changed) {
      EXPECT_GT(diff, 0.0f);  // the frame hears its own audio
    }
  }
  // The default configuration stays within the 0.5 s streaming bar.
  EXPECT_LE(UpperFaceModelConfig{}.lookahead_seconds(), 0.5);
}

TEST(UpperFaceSsim, MatchesItsDefinition) {
  std::vector<float> a = {0.1f, 0.2f, 0.3f, 0.4f}, b = {0.1f, 0.2f, 0.3f, 0.4f};
  EXPECT_NEAR(upper_face_ssim(a, b), 1.0, 1e-12);
  // A constant image has no structure: only C2 / (var + C2) of the contrast-structure term.
  std::vector<float> flat(4, 0.25f);
  const double var = 0.0125, c1 = 1e-4, c2 = 9e-4;
  EXPECT_NEAR(upper_face_ssim(flat, a),
              (2 * 0.25 * 0.25 + c1) / (2 * 0.25 * 0.25 + c1) * c2 / (var + c2), 1e-6);
  // Inverted structure scores below zero.
  std::vector<float> inverted = {0.4f, 0.3f, 0.2f, 0.1f};
  EXPECT_LT(upper_face_ssim(inverted, a), 0.0);
  // Windows: 10 frames x 2 channels, windows of 4 every 3 frames (0, 3, 6 = the last, aligned).
  std::vector<float> p(20), t(20);
  for (int i = 0; i < 20; ++i) p[i] = t[i] = 0.05f * static_cast<float>(i % 7);
  EXPECT_NEAR(mean_window_ssim(p, t, 2, 4, 3), 1.0, 1e-9);
  EXPECT_THROW(mean_window_ssim(p, t, 3, 4, 3), Error);
}

TEST(LearnedUpperFace, CommittedWeightsAnimateSpeech) {
  if (!std::filesystem::exists(default_weights())) GTEST_SKIP() << "no committed weights";
  auto model = LearnedUpperFace::load(default_weights());
  EXPECT_NE(model.config().description.find("trained by orate train upper-face"),
            std::string::npos);
  EXPECT_LE(model.config().lookahead_seconds(), 0.5);
  EXPECT_LE(std::filesystem::file_size(default_weights()), 1024u * 1024u);
  auto speech = speech::synthesize("Could you really believe what she told us yesterday?", {});
  auto features = audio::extract_features(speech.audio, {});
  FaceCues cues;
  auto grid = FaceTrack::neutral(30.0, features.frame_count);
  auto a = model.animate({speech, features, cues, grid, 1});
  auto a2 = model.animate({speech, features, cues, grid, 1});
  auto b = model.animate({speech, features, cues, grid, 2});
  ASSERT_EQ(a.frame_count, grid.frame_count);
  EXPECT_EQ(a.weights, a2.weights);
  EXPECT_NE(a.weights, b.weights);
  const auto upper = upper_face_channels();
  double brow_range = 0;
  float lo = 1, hi = 0;
  for (int i = 0; i < a.frame_count; ++i)
    for (int k = 0; k < kBlendShapeCount; ++k) {
      auto shape = static_cast<BlendShape>(k);
      float v = a.at(i, shape);
      EXPECT_GE(v, 0.0f);
      EXPECT_LE(v, 1.0f);
      if (std::find(upper.begin(), upper.end(), shape) == upper.end()) {
        EXPECT_EQ(v, 0.0f);
      }
      if (shape == BlendShape::browInnerUp) lo = std::min(lo, v), hi = std::max(hi, v);
    }
  brow_range = hi - lo;
  EXPECT_GT(brow_range, 0.05);  // the brows move with the speech
  speech::SpeechTrack silent;
  EXPECT_THROW(model.animate({silent, features, cues, grid, 1}), Error);
}
