#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include "body_test_support.hpp"
#include "orate/body/annotation.hpp"
#include "orate/core/error.hpp"
#include "test_data.hpp"

namespace orate::body {
namespace {

using ::testing::HasSubstr;
constexpr double kTimeTolerance = 1e-9;  // seconds, exact decimal inputs

TEST(Annotation, ParsesKindsTimesAndStyle) {
  const TakeAnnotation a = parse_annotation_json(
      R"({"style": ["calm", "seated"], "segments": [
          {"kind": "stop", "start": 2.5}, {"kind": "thanks", "start": 0.5, "end": 2.0, "stroke": 1.1}]})",
      "a.json");
  ASSERT_EQ(a.segments.size(), 2u);
  EXPECT_EQ(a.style, (std::vector<std::string>{"calm", "seated"}));
  EXPECT_EQ(a.segments[0].kind, text::SemanticKind::stop);
  EXPECT_FALSE(a.segments[0].end.has_value());
  EXPECT_EQ(a.segments[1].kind, text::SemanticKind::thanks);
  EXPECT_NEAR(*a.segments[1].start, 0.5, kTimeTolerance);
  EXPECT_NEAR(*a.segments[1].stroke, 1.1, kTimeTolerance);

  const auto resolved = resolve_segments(a, 4.0, 30.0, "a.json");  // sorted by start
  ASSERT_EQ(resolved.size(), 2u);
  EXPECT_EQ(resolved[0].kind, text::SemanticKind::thanks);
  EXPECT_EQ(resolved[1].kind, text::SemanticKind::stop);
  EXPECT_NEAR(resolved[1].start, 2.5, kTimeTolerance);
  EXPECT_NEAR(resolved[1].end, 4.0, kTimeTolerance);
}

TEST(Annotation, WholeTakeSegmentCoversTheTake) {
  const TakeAnnotation a = parse_annotation_json(R"({"segments": [{"kind": "greeting"}]})", "w.json");
  const auto resolved = resolve_segments(a, 3.5, 30.0, "w.json");
  ASSERT_EQ(resolved.size(), 1u);
  EXPECT_NEAR(resolved[0].start, 0.0, kTimeTolerance);
  EXPECT_NEAR(resolved[0].end, 3.5, kTimeTolerance);
}

struct BadAnnotation {
  const char* json;
  double take_seconds;
  const char* message;
};

TEST(Annotation, BadInputsNameFileAndProblem) {
  const std::vector<BadAnnotation> cases = {
      {R"({"segments": [{"kind": "wave"}]})", 4.0, "x.json: segment 0: unknown kind 'wave'"},
      {R"({"segments": [{"start": 1}]})", 4.0, "missing string field 'kind'"},
      {R"({"segments": [{"kind": "yes", "start": 1.0, "end": 9.0}]})", 4.0,
       "x.json: segment 0 (yes) ends at 9.000 s, after the take's end (4.000 s)"},
      {R"({"segments": [{"kind": "yes", "start": 5.0}]})", 4.0, "starts at 5.000 s, at or after"},
      {R"({"segments": [{"kind": "yes", "start": 2.0, "end": 1.0}]})", 4.0, "is not after start"},
      {R"({"segments": [{"kind": "yes", "start": -1.0}]})", 4.0, "expected a time of at least 0"},
      {R"({"segments": [{"kind": "yes", "start": 0, "end": 2, "stroke": 3}]})", 4.0,
       "stroke at 3.000 s, outside"},
      {R"({"segments": [{"kind": "yes", "end": 2}, {"kind": "no", "start": 1}]})", 4.0,
       "segments overlap"},
      {R"({"style": "calm"})", 4.0, "'style' must be an array"},
      {R"({"segments": [)", 4.0, "x.json: not valid JSON"},
  };
  for (const BadAnnotation& c : cases) {
    try {
      resolve_segments(parse_annotation_json(c.json, "x.json"), c.take_seconds, 30.0, "x.json");
      ADD_FAILURE() << "accepted: " << c.json;
    } catch (const Error& e) {
      EXPECT_THAT(e.what(), HasSubstr(c.message)) << c.json;
    }
  }
}

TEST(Annotation, SidecarWithoutFormatIsSomeoneElsesJson) {
  const auto dir = orate::test::temp_dir("body_sidecar");
  test::write_text(dir / "labels.json", R"({"content": 6, "style": 11})");
  EXPECT_FALSE(read_sidecar(dir / "labels.json").has_value());
  EXPECT_FALSE(read_sidecar(dir / "absent.json").has_value());
  test::write_text(dir / "ours.json",
                   R"({"format": "orate-motion-annotation", "version": 1, "segments": [{"kind": "no"}]})");
  ASSERT_TRUE(read_sidecar(dir / "ours.json").has_value());
  test::write_text(dir / "v2.json", R"({"format": "orate-motion-annotation", "version": 2})");
  EXPECT_THROW(
      {
        try {
          read_sidecar(dir / "v2.json");
        } catch (const Error& e) {
          EXPECT_THAT(e.what(), HasSubstr("version 2, this orate reads version 1"));
          throw;
        }
      },
      Error);
}

TEST(Annotation, BandaiManifestCoversEveryTakeWithAKnownKind) {
  const AnnotationManifest m = read_annotation_manifest(ORATE_SOURCE_DIR "/tests/data/motion-db/bandai.annotations.json");
  EXPECT_EQ(m.takes.size(), 81u);
  EXPECT_EQ(m.takes.at("dataset-1_bow_active_001").segments.at(0).kind, text::SemanticKind::thanks);
  EXPECT_EQ(m.takes.at("dataset-2_raise-up-left-hand_normal_002").segments.at(0).kind,
            text::SemanticKind::left);
  EXPECT_EQ(m.takes.at("dataset-1_byebye_old_001").segments.at(0).kind, text::SemanticKind::farewell);
}

}  // namespace
}  // namespace orate::body
