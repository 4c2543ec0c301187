// The expression library (assets/expressions.json, built in) and its placement.
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <algorithm>
#include <set>

#include "orate/core/error.hpp"
#include "orate/face/expression.hpp"
#include "orate/text/tags.hpp"

namespace orate::face {
namespace {

using ::testing::AllOf;
using ::testing::HasSubstr;

constexpr double kTolerance = 1e-9;

TEST(ExpressionLibrary, BuiltInHasFiftyExpressionsInEveryGroup) {
  const auto& library = default_expression_library();
  EXPECT_GE(library.expressions.size(), 50u);
  for (std::size_t t = 0; t < text::kIntentionTagCount; ++t) {
    auto tag = text::to_string(static_cast<text::IntentionTag>(t));
    const auto* group = library.find_group(tag);
    ASSERT_NE(group, nullptr) << tag;
    EXPECT_TRUE(group->intention);
    EXPECT_GE(group->expressions.size(), 4u) << tag;
  }
  for (auto name : {"thinking", "doubt", "agreement", "listening", "question", "wince", "smirk"}) {
    const auto* group = library.find_group(name);
    ASSERT_NE(group, nullptr) << name;
    EXPECT_FALSE(group->intention);
    EXPECT_GE(group->expressions.size(), 2u) << name;
  }
  int asymmetric = 0;
  for (const auto& e : library.expressions) {
    float left = 0, right = 0;
    for (const auto& [shape, weight] : e.channels) {
      auto n = name(shape);
      if (n.ends_with("Left")) left += weight;
      if (n.ends_with("Right")) right += weight;
    }
    asymmetric += std::abs(left - right) > 0.1f;
  }
  EXPECT_GE(asymmetric, 8);
}

struct BadLibrary {
  const char* what;
  std::string json;
  std::vector<std::string> message;  // substrings the error must contain
};

std::string library_with(const std::string& expression, bool all_groups = true) {
  std::string groups = R"("happiness": "intention", "sadness": "intention", "anger": "intention",
    "fear": "intention", "surprise": "intention", "disgust": "intention")";
  if (all_groups) groups += R"(, "emphasis": "intention")";
  std::string expressions;
  for (auto tag : {"happiness", "sadness", "anger", "fear", "surprise", "disgust", "emphasis"})
    if (all_groups || std::string(tag) != "emphasis")
      expressions += std::string(R"({"name": ")") + tag + R"(_a", "group": ")" + tag +
                     R"(", "onset": 0.3, "hold": 0.5, "offset": 0.5,
                        "channels": {"browInnerUp": 0.5}},)";
  if (expression.empty()) expressions.pop_back();  // the trailing comma
  return R"({"format": "orate-expressions", "version": 1, "groups": {)" + groups +
         R"(}, "expressions": [)" + expressions + expression + "]}";
}

TEST(ExpressionLibrary, BadInputNamesFileAndEntry) {
  const std::string ok = R"({"name": "fine", "group": "happiness", "onset": 0.3, "hold": 0.5,
      "offset": 0.5, "channels": {"mouthSmileLeft": 0.5}})";
  EXPECT_NO_THROW(parse_expression_library(library_with(ok), "lib.json"));
  const std::vector<BadLibrary> cases = {
      {"unknown channel",
       library_with(R"({"name": "odd", "group": "happiness", "onset": 0.3, "hold": 0.5,
           "offset": 0.5, "channels": {"mouthSmileL": 0.5}})"),
       {"lib.json", "expressions[7] 'odd'", "unknown channel 'mouthSmileL'"}},
      {"negative hold",
       library_with(R"({"name": "backwards", "group": "sadness", "onset": 0.3, "hold": -0.2,
           "offset": 0.5, "channels": {"browInnerUp": 0.5}})"),
       {"lib.json", "'backwards'", "\"hold\" -0.2"}},
      {"negative onset",
       library_with(R"({"name": "early", "group": "sadness", "onset": -1, "hold": 0.2,
           "offset": 0.5, "channels": {"browInnerUp": 0.5}})"),
       {"lib.json", "'early'", "\"onset\" -1"}},
      {"missing tag group", library_with("", false), {"lib.json", "missing group 'emphasis'"}},
      {"undeclared group",
       library_with(R"({"name": "lost", "group": "boredom", "onset": 0.3, "hold": 0.5,
           "offset": 0.5, "channels": {"browInnerUp": 0.5}})"),
       {"lib.json", "'lost'", "group 'boredom' is not declared"}},
      {"weight out of range",
       library_with(R"({"name": "loud", "group": "anger", "onset": 0.3, "hold": 0.5,
           "offset": 0.5, "channels": {"browDownLeft": 1.5}})"),
       {"lib.json", "'loud'", "weight 1.5"}},
      {"repeated channel",
       library_with(R"({"name": "twice", "group": "anger", "onset": 0.3, "hold": 0.5,
           "offset": 0.5, "channels": {"browDownLeft": 0.5, "BrowDownLeft": 0.4}})"),
       {"lib.json", "'twice'", "given twice"}},
      {"unknown field",
       library_with(R"({"name": "typo", "group": "anger", "onest": 0.3, "onset": 0.3,
           "hold": 0.5, "offset": 0.5, "channels": {"browDownLeft": 0.5}})"),
       {"lib.json", "'typo'", "unknown field \"onest\""}},
      {"duplicate name",
       library_with(R"({"name": "anger_a", "group": "anger", "onset": 0.3, "hold": 0.5,
           "offset": 0.5, "channels": {"browDownLeft": 0.5}})"),
       {"lib.json", "'anger_a'", "name used twice"}},
      {"wrong version",
       R"({"format": "orate-expressions", "version": 2, "groups": {}, "expressions": []})",
       {"lib.json", "unsupported \"version\" 2"}},
      {"not JSON", "{\"format\": ", {"lib.json", "not valid JSON"}},
  };
  for (const auto& c : cases) {
    try {
      parse_expression_library(c.json, "lib.json");
      ADD_FAILURE() << c.what << ": no error";
    } catch (const Error& e) {
      for (const auto& part : c.message) EXPECT_THAT(e.what(), HasSubstr(part)) << c.what;
    }
  }
}

TEST(ExpressionLibrary, MissingFileIsNamed) {
  EXPECT_THAT([] { load_expression_library("/nonexistent/expressions.json"); },
              ::testing::ThrowsMessage<Error>(HasSubstr("/nonexistent/expressions.json")));
}

FaceCues repeated_cues(const std::string& group, int count, double intensity) {
  FaceCues cues;
  for (int i = 0; i < count; ++i)
    cues.intentions.push_back({group, intensity, 2.0 * i, 2.0 * i + 1.5, false, false});
  return cues;
}

TEST(ExpressionPlacement, MatchesTagScalesIntensityAndNeverRepeatsAtOnce) {
  const auto& library = default_expression_library();
  for (std::size_t t = 0; t < text::kIntentionTagCount; ++t) {
    const std::string tag(text::to_string(static_cast<text::IntentionTag>(t)));
    const auto cues = repeated_cues(tag, 12, 0.6);
    const auto placed = place_expressions(library, cues, {.seed = 5});
    ASSERT_EQ(placed.size(), cues.intentions.size());
    std::set<std::size_t> used;
    for (std::size_t i = 0; i < placed.size(); ++i) {
      const auto& p = placed[i];
      const auto& cue = cues.intentions[i];
      EXPECT_EQ(p.group, tag);
      EXPECT_EQ(library.expressions[p.expression].group, tag);
      EXPECT_GE(p.intensity, 0.5 * cue.intensity);
      EXPECT_LE(p.intensity, 1.0);
      EXPECT_GE(p.apex, cue.start - kTolerance);
      EXPECT_LE(p.apex, cue.end + kTolerance);
      EXPECT_LE(p.start, p.apex);
      EXPECT_LE(p.apex, p.release);
      EXPECT_LT(p.release, p.end);
      EXPECT_DOUBLE_EQ(p.envelope(p.apex), 1.0);
      if (i > 0) {
        EXPECT_NE(p.expression, placed[i - 1].expression) << tag;
      }
      used.insert(p.expression);
    }
    EXPECT_GE(used.size(), 3u) << tag;  // variety over a dozen sentences
  }
}

TEST(ExpressionPlacement, ForcedCuesKeepTheirIntensity) {
  FaceCues cues;
  cues.intentions.push_back({"fear", 0.8, 1.0, 2.0, true, false});
  const auto placed = place_expressions(default_expression_library(), cues, {.seed = 9});
  ASSERT_EQ(placed.size(), 1u);
  EXPECT_DOUBLE_EQ(placed[0].intensity, 0.8);
  EXPECT_TRUE(placed[0].forced);
}

TEST(ExpressionPlacement, SeedsGiveOtherChoicesAndTheSameSeedTheSame) {
  const auto& library = default_expression_library();
  const auto cues = repeated_cues("happiness", 10, 0.7);
  auto names = [&](std::uint64_t seed) {
    std::vector<std::string> out;
    for (const auto& p : place_expressions(library, cues, {.seed = seed})) out.push_back(p.name);
    return out;
  };
  EXPECT_EQ(names(1), names(1));
  EXPECT_NE(names(1), names(2));
}

TEST(ExpressionPlacement, ConversationalCuesFromQuestionsPausesAndYes) {
  FaceCues cues;
  cues.phrases.push_back({0.0, 1.5, 0, true});
  cues.phrases.push_back({2.5, 3.5, 1, false});
  cues.pauses.push_back({1.5, 2.5});
  cues.yes.push_back(2.7);
  const auto placed = place_expressions(default_expression_library(), cues, {});
  std::set<std::string> groups;
  for (const auto& p : placed) {
    EXPECT_TRUE(p.conversational);
    groups.insert(p.group);
  }
  EXPECT_EQ(groups, (std::set<std::string>{"question", "thinking", "agreement"}));
  EXPECT_TRUE(
      place_expressions(default_expression_library(), cues, {.conversational = false}).empty());
}

TEST(ExpressionPlacement, UnknownGroupAndBadOptionsAreRefused) {
  FaceCues cues;
  cues.intentions.push_back({"boredom", 0.5, 0.0, 1.0, false, false});
  EXPECT_THAT([&] { place_expressions(default_expression_library(), cues, {}); },
              ::testing::ThrowsMessage<Error>(HasSubstr("'boredom'")));
  EXPECT_THROW(place_expressions(default_expression_library(), {}, {.intensity_variation = 0.8}),
               Error);
}

TEST(ExpressionRender, SumsOnTheGridWithinRange) {
  const auto& library = default_expression_library();
  FaceCues cues;
  cues.intentions.push_back({"surprise", 1.0, 0.5, 1.5, true, false});
  cues.intentions.push_back({"happiness", 1.0, 1.0, 2.5, true, false});
  const auto placed = place_expressions(library, cues, {});
  const auto grid = FaceTrack::neutral(30.0, 120);
  const auto layer = render_expressions(library, placed, grid);
  EXPECT_NO_THROW(check_face_track(layer));
  const auto& first = library.expressions[placed[0].expression];
  const int apex = static_cast<int>(std::lround(placed[0].apex * 30.0));
  for (const auto& [shape, weight] : first.channels)
    EXPECT_GE(layer.at(apex, shape), 0.9f * weight) << name(shape);
  EXPECT_EQ(layer.at(0, BlendShape::browInnerUp), 0.0f);
}

}  // namespace
}  // namespace orate::face
