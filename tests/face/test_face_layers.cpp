// The face beyond the lips through pipeline::animate: upper face, eyes, expressions and fusion
// (issue 6 acceptance), on synthesised speech.
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <map>

#include "../motion/motion_test_support.hpp"
#include "orate/core/error.hpp"
#include "orate/face/lip_metrics.hpp"
#include "orate/motion/analysis.hpp"
#include "orate/pipeline/animate.hpp"
#include "orate/text/evaluate.hpp"

namespace orate::pipeline {
namespace {

using face::BlendShape;

constexpr double kTolerance = 1e-5;
// Required by issue 6.
constexpr double kMinApexShare = 0.5;
constexpr double kMinBlinksPerMinute = 10.0, kMaxBlinksPerMinute = 25.0;

Performance perform(const std::string& text, std::uint64_t seed = 0) {
  AnimateRequest request;
  request.analyze.text = text;
  request.face.seed = seed;
  request.lip_model = LipModelChoice::coarticulation;
  return animate(request);
}

bool is_eye_channel(BlendShape s) {
  return face::group_of(s) == face::ShapeGroup::eyes;
}

// For each timed intention, an expression of its group whose apex lies in the intention's span,
// and the fused face at the apex carrying at least half of the expression's strongest channel
// at the intention's intensity. Returns the failures.
std::vector<std::string> check_intentions(const Performance& p, const std::string& text) {
  std::vector<std::string> failures;
  const auto& library = face::default_expression_library();
  for (const auto& i : p.analysis.intentions) {
    if (!i.timed) continue;
    const std::string tag(text::to_string(i.intention.tag));
    bool shown = false;
    for (const auto& e : p.expressions) {
      if (e.group != tag || e.conversational || e.apex < i.start - kTolerance ||
          e.apex > i.end + kTolerance || e.intensity < kMinApexShare * i.intention.intensity)
        continue;
      // Its strongest channel the lips do not own, in the final face at the apex.
      const auto& expression = library.expressions[e.expression];
      std::pair<BlendShape, float> strongest{BlendShape::browInnerUp, 0.0f};
      for (const auto& c : expression.channels)
        if (!face::lip_owned(c.first) && c.second > strongest.second) strongest = c;
      const double seen = p.face.sample(strongest.first, e.apex);
      if (seen >= kMinApexShare * i.intention.intensity * strongest.second) shown = true;
    }
    if (!shown) failures.push_back(tag + ": " + text);
  }
  return failures;
}

void check_set(const char* file) {
  const auto set =
      text::load_labelled(std::filesystem::path(ORATE_SOURCE_DIR) / "tests/text/data" / file);
  std::size_t tagged = 0, neutral = 0;
  std::vector<std::string> failures;
  for (const auto& item : set) {
    const auto p = perform(item.text, item.line);
    auto missing = check_intentions(p, item.text);
    failures.insert(failures.end(), missing.begin(), missing.end());
    bool has_intention = false;
    for (const auto& i : p.analysis.intentions) has_intention |= i.timed;
    tagged += has_intention;
    if (!has_intention) {
      ++neutral;
      for (const auto& e : p.expressions)
        if (!e.conversational) failures.push_back("neutral shows " + e.name + ": " + item.text);
    }
  }
  std::string list;
  for (const auto& f : failures) list += f + "\n";
  EXPECT_TRUE(failures.empty()) << list;
  EXPECT_GE(tagged, 20u);
  EXPECT_GE(neutral, 20u);
}

TEST(FaceAcceptance, EnglishSentencesShowTheirIntentions) {
  check_set("labelled_en.tsv");
}
TEST(FaceAcceptance, MandarinSentencesShowTheirIntentions) {
  check_set("labelled_zh.tsv");
}

TEST(FaceAcceptance, MarkupForcesAnExpressionAtItsIntensity) {
  const auto p =
      perform("The train leaves at nine. [emotion:disgust 0.9]The train leaves at nine.");
  ASSERT_EQ(p.expressions.size(), 1u);
  EXPECT_EQ(p.expressions[0].group, "disgust");
  EXPECT_TRUE(p.expressions[0].forced);
  EXPECT_DOUBLE_EQ(p.expressions[0].intensity, 0.9);
  EXPECT_GT(p.expressions[0].apex, p.analysis.sentences[1].start - kTolerance);
}

std::string minute_of_speech() {
  const auto set = text::load_labelled(std::filesystem::path(ORATE_SOURCE_DIR) /
                                       "tests/text/data/labelled_en.tsv");
  std::string text;
  for (std::size_t i = 0; i < 40 && i < set.size(); ++i) text += set[i].text + " ";
  return text;
}

TEST(FaceAcceptance, BlinkRateOverAMinuteOfSpeech) {
  const std::string text = minute_of_speech();
  for (std::uint64_t seed : {0u, 1u, 2u}) {
    const auto p = perform(text, seed);
    const double minutes = p.face.duration() / 60.0;
    ASSERT_GE(minutes, 1.0);
    const double rate = static_cast<double>(p.blinks.size()) / minutes;
    EXPECT_GE(rate, kMinBlinksPerMinute) << "seed " << seed;
    EXPECT_LE(rate, kMaxBlinksPerMinute) << "seed " << seed;
    for (const auto& b : p.blinks) {
      EXPECT_GE(b.duration, 0.1 - kTolerance);
      EXPECT_LE(b.duration, 0.3 + kTolerance);
      // Both eyes shut at the closure frame.
      const int frame = static_cast<int>(std::lround((b.start + 0.3 * b.duration) * p.face.fps));
      if (frame < p.face.frame_count) {
        EXPECT_FLOAT_EQ(p.face.at(frame, BlendShape::eyeBlinkLeft), 1.0f);
        EXPECT_FLOAT_EQ(p.face.at(frame, BlendShape::eyeBlinkRight), 1.0f);
      }
    }
  }
}

TEST(FaceAcceptance, BlinksAndGazeTouchOnlyEyeChannels) {
  const auto p = perform("Peter Piper picked a peck of pickled peppers, maybe more?");
  const auto cues = face_cues(p.analysis);
  const auto eyes = face::animate_eyes(cues, p.lips, {.seed = 4});
  ASSERT_FALSE(eyes.blinks.empty());
  for (int f = 0; f < eyes.track.frame_count; ++f)
    for (auto s : face::all_blend_shapes())
      if (!is_eye_channel(s)) {
        ASSERT_EQ(eyes.track.at(f, s), 0.0f) << face::name(s);
      }
  // Fused with and without the eyes: every other channel is the same.
  face::FaceLayers with, without;
  with.eyes = eyes.track;
  const auto a = face::fuse_face(p.lips, p.analysis.speech, with);
  const auto b = face::fuse_face(p.lips, p.analysis.speech, without);
  for (int f = 0; f < a.frame_count; ++f)
    for (auto s : face::all_blend_shapes())
      if (!is_eye_channel(s)) {
        ASSERT_EQ(a.at(f, s), b.at(f, s)) << face::name(s);
      }
}

const char* kEmotionalBilabials[] = {
    "[emotion:surprise 1]Bob brought a big blue bucket of berries to the bumpy boat.",
    "[emotion:happiness 1]My mom made amazing plum pie for the party, maybe more.",
    "[emotion:disgust 1]Please put the pumpkin pulp back in the brown paper bag.",
    "[emotion:fear 1]The baby bumped the lamp, and the bulb broke with a pop.",
    "[emotion:anger 1]Bring me the map, the mop and the pump by Monday morning!",
    "[emotion:sadness 1]Members of the public may submit problems by the tenth of the month.",
};

TEST(FaceAcceptance, WeightsInRangeChangesBoundedClosuresKept) {
  const face::FusionOptions fusion;
  for (const char* text : kEmotionalBilabials) {
    const auto p = perform(text);
    ASSERT_FALSE(p.expressions.empty()) << text;
    EXPECT_NO_THROW(face::check_face_track(p.face));
    ASSERT_TRUE(p.face.has_rotations());
    for (float r : p.face.rotations) ASSERT_TRUE(std::isfinite(r));
    // The closure rate of the lips is the fused face's.
    const auto before = face::bilabial_closure(p.lips, p.analysis.speech);
    const auto after = face::bilabial_closure(p.face, p.analysis.speech);
    EXPECT_GT(before.total, 3) << text;
    EXPECT_EQ(after.closed, before.closed) << text;
    // Per-frame change: the lips' own, plus the rate limit of what fusion adds (and, on the
    // channels the lips own, the fade of expressions into speech); eyeBlink closes freely.
    const double fps = p.face.fps;
    const double ramp_step = 1.0 / (fusion.speech_ramp_seconds * fps);
    for (auto s : face::all_blend_shapes()) {
      const bool gaze = face::name(s).starts_with("eyeLook");
      const bool blink = s == BlendShape::eyeBlinkLeft || s == BlendShape::eyeBlinkRight;
      double bound = (gaze ? fusion.gaze_rate : fusion.upper_rate) / fps;
      if (face::lip_owned(s)) bound += ramp_step;
      for (int f = 1; f < p.face.frame_count; ++f) {
        const double change = p.face.at(f, s) - p.face.at(f - 1, s);
        const double lips = std::abs(p.lips.at(f, s) - p.lips.at(f - 1, s));
        if (blink) {
          if (change < 0) {
            ASSERT_LE(-change, fusion.blink_open_rate / fps + kTolerance);
          }
          continue;
        }
        ASSERT_LE(std::abs(change), lips + bound + kTolerance)
            << face::name(s) << " frame " << f << ": " << text;
      }
    }
  }
}

double upper_difference(const face::FaceTrack& a, const face::FaceTrack& b) {
  double sum = 0.0;
  for (int f = 0; f < a.frame_count; ++f)
    for (auto s : face::upper_face_channels()) sum += std::abs(a.at(f, s) - b.at(f, s));
  return sum / a.frame_count;
}

TEST(FaceAcceptance, SeedsGiveOtherUpperFacesTheSameSeedTheSame) {
  // One analysis (synthesis inside one process is not bit-identical from call to call).
  const auto p = perform("I think we should really try this. It is important, isn't it?");
  auto face = [&](std::uint64_t seed) {
    FaceOptions options;
    options.seed = seed;
    return animate_face(p.analysis, p.lips, nullptr, options).face;
  };
  const auto a = face(1), a2 = face(1), b = face(2);
  EXPECT_EQ(a.weights, a2.weights);
  EXPECT_EQ(a.rotations, a2.rotations);
  EXPECT_GT(upper_difference(a, b), 0.005);
  // Something moves at all: brows rise on the accents.
  float brow = 0.0f;
  for (int f = 0; f < a.frame_count; ++f) brow = std::max(brow, a.at(f, BlendShape::browInnerUp));
  EXPECT_GT(brow, 0.15f);
}

TEST(FaceAcceptance, TwoSentencesNeverMoveTheSame) {
  const std::string sentence = "We shipped the new version on Monday.";
  const auto p = perform(sentence + " " + sentence);
  ASSERT_EQ(p.analysis.sentences.size(), 2u);
  const auto& s0 = p.analysis.sentences[0];
  const auto& s1 = p.analysis.sentences[1];
  double difference = 0.0;
  const double length = std::min(s0.end - s0.start, s1.end - s1.start);
  int frames = 0;
  for (double t = 0.0; t < length; t += 1.0 / p.face.fps, ++frames)
    for (auto s : face::upper_face_channels())
      difference += std::abs(p.face.sample(s, s0.start + t) - p.face.sample(s, s1.start + t));
  EXPECT_GT(difference / frames, 0.005);
}

TEST(FaceAcceptance, JsonCarriesRotationsExpressionsAndBlinks) {
  const auto p = perform("[emotion:happiness 0.8]What a lovely day it is!");
  const auto json = to_json(p);
  const auto& face = json["face"];
  EXPECT_EQ(face["rotation_channels"].size(), 9u);
  EXPECT_EQ(face["rotations"].size(), static_cast<std::size_t>(p.face.frame_count));
  ASSERT_GE(face["expressions"].size(), 1u);
  EXPECT_EQ(face["expressions"][0]["group"], "happiness");
  EXPECT_EQ(face["blinks"].size(), p.blinks.size());
}

// A clip on the Mixamo test skeleton (facing +Z, left on +X) whose head turns by `turn`.
motion::Clip turned_head(const motion::Quat& turn, int frames) {
  motion::Clip clip;
  clip.skeleton = motion::test::make_mixamo_skeleton();
  clip.frame_rate = 30.0;
  const int head = motion::map_bones(clip.skeleton).require(motion::Bone::head);
  for (int f = 0; f < frames; ++f) {
    auto pose = clip.skeleton.rest_pose();
    pose.rotations[static_cast<std::size_t>(head)] = turn;
    clip.frames.push_back(pose);
  }
  return clip;
}

TEST(HeadRotations, YawPitchRollInLiveLinkRadians) {
  using motion::Quat;
  using motion::Vec3;
  const auto grid = face::FaceTrack::neutral(30.0, 10);
  const double angle = 0.35;
  const Vec3 forward = Vec3::UnitZ(), right = -Vec3::UnitX(), up = Vec3::UnitY();
  struct Case {
    const char* what;
    Vec3 axis;  // turning forward (or up) towards the named direction
    int rotation;
  };
  const Case cases[] = {
      {"towards the right", forward.cross(right), 0},
      {"nod down", forward.cross(-up), 1},
      {"tilt to the right shoulder", up.cross(right), 2},
  };
  for (const auto& c : cases) {
    const auto clip = turned_head(Quat(Eigen::AngleAxisd(angle, c.axis.normalized())), 10);
    const auto head = head_rotations(clip, grid);
    ASSERT_EQ(head.size(), 30u);
    for (int k = 0; k < 3; ++k)
      EXPECT_NEAR(head[27 + k], k == c.rotation ? angle : 0.0, 1e-4) << c.what << " " << k;
  }
  const auto rest = head_rotations(turned_head(Quat::Identity(), 3), grid);
  for (float r : rest) EXPECT_NEAR(r, 0.0, 1e-6);
}

TEST(HeadRotations, GoIntoTheFusedFace) {
  const auto clip = turned_head(motion::Quat(Eigen::AngleAxisd(0.2, motion::Vec3::UnitY())), 5);
  const auto p = perform("Hello there.");
  face::FaceLayers layers;
  layers.head = head_rotations(clip, p.lips);
  const auto fused = face::fuse_face(p.lips, p.analysis.speech, layers);
  EXPECT_NEAR(fused.at(0, face::Rotation::headYaw), -0.2, 1e-4);  // +Y turns to the left
  layers.head.pop_back();
  EXPECT_THROW(face::fuse_face(p.lips, p.analysis.speech, layers), Error);
}

}  // namespace
}  // namespace orate::pipeline
