// The body stage of the pipeline: rhythm envelope, cues, and animate() with a motion database
// (the body tests' tiny synthetic database).
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <algorithm>
#include <numeric>

#include "../body/body_test_support.hpp"
#include "orate/pipeline/animate.hpp"
#include "orate/pipeline/body_eval.hpp"
#include "test_data.hpp"

namespace orate::pipeline {
namespace {

using ::testing::HasSubstr;

class BodyStage : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    const auto dir = test::temp_dir("pipeline-body");
    body::test::write_tiny_database(dir);
    db_ = new body::MotionDatabase(body::build_motion_database(dir));
  }
  static void TearDownTestSuite() {
    delete db_;
    db_ = nullptr;
  }
  static Performance perform(const std::string& text, std::uint64_t seed) {
    AnimateRequest request;
    request.analyze.text = text;
    request.motion_database = db_;
    request.body.retrieval.seed = seed;
    return animate(request);
  }
  static body::MotionDatabase* db_;
};
body::MotionDatabase* BodyStage::db_ = nullptr;

TEST_F(BodyStage, EnvelopeFollowsSpeechAndIsSilentInPauses) {
  AnalyzeRequest request;
  request.text = "One two three. [pause 1000ms] Four five six.";
  const Analysis analysis = analyze(request);
  const double duration = analysis.speech.audio.duration();
  const auto envelope = speech_envelope(analysis.features, 30.0, duration);
  ASSERT_EQ(envelope.size(), static_cast<std::size_t>(std::lround(duration * 30.0)));
  ASSERT_EQ(analysis.pauses.size(), 1u);
  const auto& pause = analysis.pauses.front();
  double in_pause = 0.0, in_speech = 0.0;
  int pause_frames = 0, speech_frames = 0;
  for (std::size_t f = 0; f < envelope.size(); ++f) {
    EXPECT_TRUE(std::isfinite(envelope[f]) && envelope[f] >= 0.0f);
    const double t = static_cast<double>(f) / 30.0;
    if (t > pause.start + 0.15 && t < pause.end - 0.15) {
      in_pause += envelope[f];
      ++pause_frames;
    } else if (t > analysis.speech.words.front().start && t < pause.start - 0.1) {
      in_speech += envelope[f];
      ++speech_frames;
    }
  }
  ASSERT_GT(pause_frames, 10);
  EXPECT_EQ(in_pause, 0.0);
  EXPECT_GT(in_speech / speech_frames, 0.2);

  // Another frame rate: the same curve, resampled.
  EXPECT_EQ(speech_envelope(analysis.features, 60.0, duration).size(),
            static_cast<std::size_t>(std::lround(duration * 60.0)));
  EXPECT_THAT(body::test::error_of([&] { speech_envelope(analysis.features, 0.0, duration); }),
              HasSubstr("frame rate"));
  EXPECT_THAT(body::test::error_of([&] { speech_envelope(analysis.features, 30.0, -1.0); }),
              HasSubstr("duration"));
}

TEST_F(BodyStage, CuesAreTheTimedSemanticTags) {
  AnalyzeRequest request;
  request.text = "Thank you. I have three ideas.";
  const Analysis analysis = analyze(request);
  std::vector<std::size_t> tags, unstressed;
  const auto cues = semantic_cues(analysis, &tags, &unstressed);
  ASSERT_EQ(tags.size(), cues.size());
  // Every timed tag is a cue or an unstressed pronoun.
  ASSERT_EQ(cues.size() + unstressed.size(), analysis.semantic.size());
  for (std::size_t i = 0; i < cues.size(); ++i) {
    const auto& tag = analysis.semantic[tags[i]];
    EXPECT_EQ(cues[i].kind, tag.tag.kind);
    EXPECT_DOUBLE_EQ(cues[i].stroke_time, tag.stroke);
  }
  EXPECT_EQ(cues.front().kind, text::SemanticKind::thanks);
  for (std::size_t tag : unstressed) EXPECT_EQ(analysis.semantic[tag].tag.kind, text::SemanticKind::self);
}

TEST_F(BodyStage, OnlyStressedPronounsGetAGesture) {
  AnalyzeRequest request;
  request.text = "I have three ideas.";
  Analysis analysis = analyze(request);
  std::size_t self = analysis.semantic.size();
  for (std::size_t i = 0; i < analysis.semantic.size(); ++i)
    if (analysis.semantic[i].tag.kind == text::SemanticKind::self) self = i;
  ASSERT_LT(self, analysis.semantic.size());
  const auto& word = analysis.semantic[self];
  const auto is_cue = [&](const Analysis& a) {
    std::vector<std::size_t> tags, unstressed;
    semantic_cues(a, &tags, &unstressed);
    const bool cue = std::find(tags.begin(), tags.end(), self) != tags.end();
    EXPECT_NE(cue, std::find(unstressed.begin(), unstressed.end(), self) != unstressed.end());
    return cue;
  };
  // No accent on "I", a strong one on "three": left to the rhythm.
  analysis.features.accents = {{word.end + 0.3, 1.0f}};
  EXPECT_FALSE(is_cue(analysis));
  // The phrase leans on "I": a gesture.
  analysis.features.accents = {{(word.start + word.end) / 2, 0.9f}, {word.end + 0.3, 1.0f}};
  EXPECT_TRUE(is_cue(analysis));
  // A weak accent, or one well below its neighbour's: none.
  analysis.features.accents = {{(word.start + word.end) / 2, 0.3f}};
  EXPECT_FALSE(is_cue(analysis));
  analysis.features.accents = {{(word.start + word.end) / 2, 0.5f}, {word.end + 0.3, 1.0f}};
  EXPECT_FALSE(is_cue(analysis));
  // Markup asks for it: a gesture whatever the accents.
  analysis.features.accents.clear();
  analysis.semantic[self].tag.forced = true;
  EXPECT_TRUE(is_cue(analysis));
  // Other kinds are not held back.
  for (std::size_t i = 0; i < analysis.semantic.size(); ++i)
    if (i != self) {
      std::vector<std::size_t> tags;
      semantic_cues(analysis, &tags);
      EXPECT_NE(std::find(tags.begin(), tags.end(), i), tags.end());
    }
}

TEST_F(BodyStage, AnimateAddsBodyMotionThatPerformsTheText) {
  const std::string text =
      "We waited a long time for this day, and there is a lot to say. Thank you all for coming.";
  const Performance a = perform(text, 1);
  ASSERT_TRUE(a.body.has_value());
  const auto& body = *a.body;
  // One body frame per face frame, at the face's rate.
  EXPECT_EQ(body.clip.frame_rate, a.face.fps);
  EXPECT_EQ(body.clip.frame_count(), a.face.frame_count);
  // The plan covers the speech from its first word without gaps (its first node may have begun
  // before the word, in the lead-in's silence, where the body rests).
  ASSERT_FALSE(body.plan.nodes.empty());
  const double first_word = a.analysis.speech.words.front().start;
  EXPECT_GT(first_word, 0.4);
  EXPECT_LE(body.plan.nodes.front().start_seconds, first_word);
  EXPECT_GE(body.plan.nodes.front().start_seconds,
            first_word - body::RetrievalOptions{}.max_lead_seconds - 1.0 / db_->frame_rate);
  EXPECT_NEAR(body.plan.nodes.back().end_seconds, a.analysis.speech.audio.duration(), 1e-9);
  for (std::size_t i = 1; i < body.plan.nodes.size(); ++i)
    EXPECT_EQ(body.plan.nodes[i].start_seconds, body.plan.nodes[i - 1].end_seconds);
  ASSERT_EQ(body.sources.size(), body.plan.nodes.size());
  // It starts and ends at rest, the speech's lead-in and tail giving it the time.
  const body::RestAtEnds rest = body::rest_at_ends(body.clip, db_->bones);
  EXPECT_TRUE(rest.starts_at_rest) << rest.start_still_seconds << " s, " << rest.start_hand_height;
  EXPECT_TRUE(rest.ends_at_rest) << rest.end_still_seconds << " s, " << rest.end_hand_height;

  // "Thank" gets the database's thanks gesture, its stroke near the keyword's.
  const auto thanks = std::find_if(a.analysis.semantic.begin(), a.analysis.semantic.end(),
                                   [](const auto& t) { return t.tag.kind == text::SemanticKind::thanks; });
  ASSERT_NE(thanks, a.analysis.semantic.end());
  const auto performed = std::find_if(body.sources.begin(), body.sources.end(), [](const auto& s) {
    return s.kind == text::SemanticKind::thanks;
  });
  ASSERT_NE(performed, body.sources.end());
  EXPECT_LT(std::abs(performed->stroke - thanks->stroke), 0.3);

  // The JSON carries the plan; another seed gives another motion, the same seed the same.
  const auto json = to_json(a);
  ASSERT_TRUE(json.contains("body"));
  const auto& nodes = json["body"]["plan"]["nodes"];
  ASSERT_EQ(nodes.size(), body.plan.nodes.size());
  EXPECT_EQ(nodes[0]["source"].get<std::string>().substr(0, 5), "take_");
  bool names_thanks = false;
  for (const auto& node : nodes)
    names_thanks |= node["kind"] == "thanks" && node.contains("word") && node["word"] == "Thank";
  EXPECT_TRUE(names_thanks) << nodes.dump();
  const auto& pauses = json["body"]["plan"]["pauses"];
  ASSERT_TRUE(pauses.is_array());
  ASSERT_EQ(pauses.size(), body.plan.pauses.size());
  for (std::size_t i = 0; i < pauses.size(); ++i)
    EXPECT_NEAR(pauses[i]["end"].get<double>(), body.plan.pauses[i].end_seconds, 1e-3);

  // The same analysis with the same seed: the same motion; another seed: another motion.
  // (espeak-ng's samples differ slightly between syntheses in one process, so the analysis is
  // reused rather than made again.)
  BodyOptions options;
  options.retrieval.seed = 1;
  const BodyPerformance same = animate_body(a.analysis, *db_, options);
  options.retrieval.seed = 2;
  const BodyPerformance other = animate_body(a.analysis, *db_, options);
  EXPECT_EQ(plan_json(same, a.analysis).dump(), plan_json(body, a.analysis).dump());
  double same_diff = 0.0, other_diff = 0.0;
  for (std::size_t f = 0; f < body.clip.frames.size(); ++f)
    for (std::size_t j = 0; j < body.clip.frames[f].rotations.size(); ++j) {
      const auto& q = body.clip.frames[f].rotations[j];
      same_diff += q.angularDistance(same.clip.frames[f].rotations[j]);
      other_diff += q.angularDistance(other.clip.frames[f].rotations[j]);
    }
  EXPECT_EQ(same_diff, 0.0);
  EXPECT_GT(other_diff, 0.0);
}

TEST(BodyPlanJson, PauseEndsInsideTheSpeechAreJoins) {
  auto performance = nlohmann::json::parse(R"({"body": {"plan": {
      "nodes": [
        {"start": 0, "end": 1, "source": "a", "first_frame": 0, "end_frame": 30, "kind": "beat", "stroke": 0.5},
        {"start": 1, "end": 2.5, "source": "a", "first_frame": 30, "end_frame": 75, "kind": "beat", "stroke": 1.7}],
      "pauses": [{"start": 0.5, "end": 0.9}, {"start": 2.0, "end": 2.5}]}}})");
  // The second node continues its take: no join there; the last pause ends with the speech.
  EXPECT_THAT(read_body_plan(performance, "p.json").joins, ::testing::ElementsAre(0.9));
  performance["body"]["plan"]["pauses"][0]["start"] = 1.0;
  EXPECT_THAT(body::test::error_of([&] { read_body_plan(performance, "p.json"); }),
              HasSubstr("p.json: body.plan.pauses[0] ends before it starts"));
  performance["body"]["plan"]["pauses"] = 3;
  EXPECT_THAT(body::test::error_of([&] { read_body_plan(performance, "p.json"); }),
              HasSubstr("p.json: body.plan.pauses is not an array"));
}

TEST(BodyPlanJson, TagsLeftToBeatsAreNotCountedAsWanted) {
  auto performance = nlohmann::json::parse(R"({
      "semantic": [{"kind": "self", "stroke": 0.2}, {"kind": "three", "stroke": 0.6},
                   {"kind": "you", "stroke": 1.2}, {"kind": "here", "stroke": 1.8}],
      "body": {"plan": {
        "nodes": [{"start": 0, "end": 2, "source": "a", "first_frame": 0, "end_frame": 60, "kind": "three", "stroke": 0.6}],
        "beat_fallback": [3], "unstressed_pronouns": [0, 2]}}})");
  const BodyPlanSummary summary = read_body_plan(performance, "p.json");
  ASSERT_EQ(summary.tags.size(), 1u);
  EXPECT_EQ(summary.tags[0].kind, text::SemanticKind::three);
  EXPECT_EQ(summary.fallback_tags, 1);
  EXPECT_EQ(summary.unstressed_tags, 2);
  performance["body"]["plan"]["unstressed_pronouns"] = {-1};
  EXPECT_THAT(body::test::error_of([&] { read_body_plan(performance, "p.json"); }),
              HasSubstr("p.json: body.plan.unstressed_pronouns holds a non-index"));
}

TEST_F(BodyStage, NoDatabaseNoBody) {
  AnimateRequest request;
  request.analyze.text = "Hello there.";
  const Performance p = animate(request);
  EXPECT_FALSE(p.body.has_value());
  EXPECT_FALSE(to_json(p).contains("body"));
}

}  // namespace
}  // namespace orate::pipeline
