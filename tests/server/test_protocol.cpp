// The live protocol's messages (protocol.hpp, docs/protocol.md): parsing what clients send,
// encoding what the server sends.
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <cmath>
#include <cstring>
#include <functional>
#include <limits>
#include <string>
#include <vector>

#include "orate/face/arkit.hpp"
#include "orate/server/protocol.hpp"

namespace orate::server {
namespace {

using ::testing::HasSubstr;
using nlohmann::json;

// Frame values go out with 4 decimals.
constexpr double kJsonRounding = 0.5e-4 + 1e-7;

// The code and message of the ProtocolError that f throws ("(none)" when it throws none).
template <typename F>
std::pair<std::string, std::string> protocol_error(F&& f) {
  try {
    f();
  } catch (const ProtocolError& e) {
    return {e.code(), e.what()};
  }
  return {"(none)", ""};
}

std::pair<std::string, std::string> open_error(const json& open) {
  return protocol_error([&] { parse_open(open); });
}

json open_with(const char* field, json value) {
  json open{{"type", "open"}, {"protocol", 1}};
  open[field] = std::move(value);
  return open;
}

// A two-joint skeleton message with `change` applied to joint 1.
json skeleton_with(const std::function<void(json&)>& change) {
  json joints = json::array();
  joints.push_back({{"name", "Hips"}, {"parent", -1}, {"translation", {0, 1, 0}},
                    {"rotation", {0, 0, 0, 1}}});
  joints.push_back({{"name", "Spine"}, {"parent", 0}, {"translation", {0, 0.1, 0}},
                    {"rotation", {0, 0, 0, 1}}});
  change(joints[1]);
  return open_with("skeleton", json{{"joints", joints}});
}

std::vector<std::uint8_t> unbase64(const std::string& text) {
  auto digit = [](char c) -> int {
    if (c >= 'A' && c <= 'Z') return c - 'A';
    if (c >= 'a' && c <= 'z') return c - 'a' + 26;
    if (c >= '0' && c <= '9') return c - '0' + 52;
    if (c == '+') return 62;
    if (c == '/') return 63;
    return -1;
  };
  std::vector<std::uint8_t> out;
  std::uint32_t bits = 0;
  int count = 0;
  for (char c : text) {
    if (c == '=') break;
    const int d = digit(c);
    if (d < 0) ADD_FAILURE() << "not a base64 digit: " << c;
    bits = (bits << 6) | static_cast<std::uint32_t>(d);
    count += 6;
    if (count >= 8) {
      count -= 8;
      out.push_back(static_cast<std::uint8_t>((bits >> count) & 0xFF));
    }
  }
  return out;
}

template <typename T>
T read_at(const std::string& bytes, std::size_t offset) {
  T value{};
  if (offset + sizeof(T) > bytes.size()) {
    ADD_FAILURE() << "read past the end at " << offset;
    return value;
  }
  std::memcpy(&value, bytes.data() + offset, sizeof(T));
  return value;
}

LiveFrame sample_frame(std::size_t joints, const std::string& utterance) {
  LiveFrame frame;
  frame.index = 37;
  for (std::size_t k = 0; k < frame.face.size(); ++k)
    frame.face[k] = static_cast<float>(k) / 51.0f;
  for (std::size_t k = 0; k < frame.head.size(); ++k)
    frame.head[k] = -0.3f + 0.07f * static_cast<float>(k);
  frame.root = {0.01f, 0.97f, -0.02f};
  for (std::size_t j = 0; j < joints; ++j) {
    const float a = 0.01f * static_cast<float>(j);
    frame.joints.push_back({std::sin(a), 0.0f, 0.0f, std::cos(a)});
  }
  frame.utterance = utterance;
  return frame;
}

// --- parse_message ---

TEST(ParseMessage, AcceptsAnObjectWithAStringType) {
  const Message m = parse_message(R"({"type":"say","text":"hi","extra":[1,2]})");
  EXPECT_EQ(m.type, "say");
  EXPECT_EQ(m.json.at("text"), "hi");
}

TEST(ParseMessage, RefusesWhatIsNotAMessage) {
  // Not JSON at all, or truncated, or invalid UTF-8 inside a string.
  for (const char* text : {"", "hello", "{\"type\":\"ping\"", "{type: ping}", "{\"type\":\"\xff\"}"}) {
    const auto [code, message] = protocol_error([&] { parse_message(text); });
    EXPECT_EQ(code, "bad_json") << text;
    EXPECT_FALSE(message.empty());
  }
  // JSON, but not an object.
  for (const char* text : {"[]", "[{\"type\":\"ping\"}]", "\"ping\"", "42", "null", "true"}) {
    const auto [code, message] = protocol_error([&] { parse_message(text); });
    EXPECT_EQ(code, "bad_json") << text;
    EXPECT_THAT(message, HasSubstr("object")) << text;
  }
  // An object without a string type.
  for (const char* text : {"{}", R"({"kind":"ping"})", R"({"type":null})", R"({"type":5})",
                           R"({"type":["ping"]})"}) {
    const auto [code, message] = protocol_error([&] { parse_message(text); });
    EXPECT_EQ(code, "bad_message") << text;
    EXPECT_THAT(message, HasSubstr("type")) << text;
  }
}

TEST(ParseMessage, FieldsAreTypeChecked) {
  const json m = json::parse(R"({"s":"x","n":2.5,"null":null,"wrong":true})");
  EXPECT_EQ(string_field(m, "s", "d"), "x");
  EXPECT_EQ(string_field(m, "absent", "d"), "d");
  EXPECT_EQ(string_field(m, "null", "d"), "d");
  EXPECT_EQ(number_field(m, "n", 1.0), 2.5);
  EXPECT_EQ(number_field(m, "absent", 1.0), 1.0);
  EXPECT_EQ(protocol_error([&] { string_field(m, "n", ""); }).first, "bad_message");
  EXPECT_THAT(protocol_error([&] { number_field(m, "wrong", 0.0); }).second, HasSubstr("'wrong'"));
  EXPECT_EQ(protocol_error([&] { number_field(m, "s", 0.0); }).first, "bad_message");
}

// --- parse_open ---

TEST(ParseOpen, Defaults) {
  const OpenRequest r = parse_open(json{{"type", "open"}, {"protocol", 1}});
  EXPECT_EQ(r.live.fps, 30.0);
  EXPECT_EQ(r.live.lookahead, 0.5);
  EXPECT_EQ(r.live.language, "");
  EXPECT_EQ(r.live.tts.voice, "");
  EXPECT_EQ(r.live.tts.engine, speech::TtsEngine::espeak);
  EXPECT_EQ(r.live.tts.rate_wpm, 175);
  EXPECT_EQ(r.live.seed, 0u);
  EXPECT_FALSE(r.binary_frames);
  EXPECT_TRUE(r.audio);
  EXPECT_TRUE(r.live.morph_targets.empty());
  EXPECT_EQ(r.live.skeleton, nullptr);
}

TEST(ParseOpen, TakesEveryField) {
  const OpenRequest r = parse_open(json::parse(R"({"type":"open","protocol":1,"fps":60,
      "lookahead":2,"language":"de","voice":"f3","engine":"espeak","rate":450,"seed":12345,
      "frames":"binary","audio":false,"unknown":{"ignored":true}})"));
  EXPECT_EQ(r.live.fps, 60.0);
  EXPECT_EQ(r.live.lookahead, 2.0);
  EXPECT_EQ(r.live.language, "de");
  EXPECT_EQ(r.live.tts.voice, "f3");
  EXPECT_EQ(r.live.tts.engine, speech::TtsEngine::espeak);
  EXPECT_EQ(r.live.tts.rate_wpm, 450);
  const OpenRequest flite = parse_open(json::parse(
      R"({"type":"open","protocol":1,"engine":"flite","voice":"slt"})"));
  EXPECT_EQ(flite.live.tts.engine, speech::TtsEngine::flite);
  EXPECT_EQ(flite.live.tts.voice, "slt");
  EXPECT_EQ(r.live.seed, 12345u);
  EXPECT_TRUE(r.binary_frames);
  EXPECT_FALSE(r.audio);
  // The ranges' ends are in.
  EXPECT_EQ(parse_open(open_with("fps", 120)).live.fps, 120.0);
  EXPECT_EQ(parse_open(open_with("fps", 0.5)).live.fps, 0.5);
  EXPECT_EQ(parse_open(open_with("lookahead", 0.1)).live.lookahead, 0.1);
  EXPECT_EQ(parse_open(open_with("rate", 80)).live.tts.rate_wpm, 80);
  EXPECT_EQ(parse_open(open_with("protocol", 1.0)).live.fps, 30.0);
  // null is as good as absent.
  EXPECT_EQ(parse_open(open_with("fps", nullptr)).live.fps, 30.0);
}

TEST(ParseOpen, TakesMorphTargets) {
  EXPECT_TRUE(parse_open(open_with("morph_targets", json::array())).live.morph_targets.empty());
  EXPECT_EQ(parse_open(open_with("morph_targets", {"viseme_aa", "jawOpen", "blink"})).live.morph_targets,
            (std::vector<std::string>{"viseme_aa", "jawOpen", "blink"}));
  for (const json& bad : {json("jawOpen"), json({1, 2}), json({"a", ""}), json({{"a", 1}}),
                          json(std::vector<std::string>(4097, "t"))}) {
    const auto [code, message] = open_error(open_with("morph_targets", bad));
    EXPECT_EQ(code, "bad_message") << bad.dump().substr(0, 80);
    EXPECT_THAT(message, HasSubstr("morph_targets")) << bad.dump().substr(0, 80);
  }
}

TEST(ParseOpen, RefusesTheProtocolVersion) {
  for (const json& version : {json(nullptr), json(0), json(2), json(1.5), json(-1)}) {
    json open{{"type", "open"}};
    if (!version.is_null()) open["protocol"] = version;
    const auto [code, message] = open_error(open);
    EXPECT_EQ(code, "bad_message") << version;
    EXPECT_THAT(message, HasSubstr("protocol")) << version;
  }
  EXPECT_EQ(open_error(open_with("protocol", "1")).first, "bad_message");
}

TEST(ParseOpen, RefusesEveryBadField) {
  struct Case {
    const char* field;
    json value;
  };
  const std::vector<Case> cases = {
      {"fps", 0},          {"fps", -30},      {"fps", 120.5},     {"fps", 1000},
      {"fps", "30"},       {"lookahead", 0.05}, {"lookahead", 2.5}, {"lookahead", 0},
      {"lookahead", "1"},  {"engine", "festival"}, {"engine", ""}, {"engine", 1},
      {"voice", 3},        {"language", true}, {"rate", 79},     {"rate", 451},
      {"language", "xx-nowhere"}, {"voice", "no-such-voice"},
      {"rate", -175},      {"rate", "fast"},  {"seed", -1},      {"seed", 1.5},
      {"seed", 1e300},     {"seed", "7"},     {"frames", "xml"}, {"frames", ""},
      {"frames", true},    {"audio", "yes"},  {"audio", 1},      {"skeleton", "Hips"},
      {"skeleton", json::array()},
  };
  for (const Case& c : cases) {
    const auto [code, message] = open_error(open_with(c.field, c.value));
    EXPECT_EQ(code, "bad_message") << c.field << " = " << c.value;
    EXPECT_THAT(message, HasSubstr(c.field)) << c.field << " = " << c.value;
  }
}

TEST(ParseOpen, ReadsAClientSkeleton) {
  const OpenRequest r = parse_open(skeleton_with([](json& spine) {
    spine["rotation"] = {0, 0, 2, 0};  // normalised
  }));
  ASSERT_NE(r.live.skeleton, nullptr);
  const ClientSkeleton& s = *r.live.skeleton;
  ASSERT_EQ(s.skeleton.size(), 2);
  EXPECT_EQ(s.skeleton.joint(0).name, "Hips");
  EXPECT_EQ(s.skeleton.joint(1).parent, 0);
  EXPECT_NEAR(s.skeleton.joint(1).offset.y(), 0.1, 1e-12);
  ASSERT_EQ(s.rest.rotations.size(), 2u);
  ASSERT_EQ(s.rest.translations.size(), 2u);
  EXPECT_NEAR(s.rest.translations[0].y(), 1.0, 1e-12);
  EXPECT_NEAR(s.rest.rotations[1].z(), 1.0, 1e-12);  // x y z w = 0 0 1 0
  EXPECT_NEAR(s.rest.rotations[1].w(), 0.0, 1e-12);
  // Translation and rotation default to the identity transform.
  json root = json::object();
  root["name"] = "Root";
  const OpenRequest bare = parse_open(open_with("skeleton", json{{"joints", json::array({root})}}));
  EXPECT_EQ(bare.live.skeleton->skeleton.joint(0).parent, -1);
  EXPECT_EQ(bare.live.skeleton->rest.rotations[0].w(), 1.0);
}

TEST(ParseOpen, RefusesABadSkeleton) {
  struct Case {
    const char* what;
    json open;
    const char* expected;  // in the message
  };
  std::vector<Case> cases = {
      {"no joints", open_with("skeleton", json::object()), "joints"},
      {"empty joints", open_with("skeleton", json{{"joints", json::array()}}), "non-empty"},
      {"joints not an array", open_with("skeleton", json{{"joints", "Hips"}}), "joints"},
      {"joint not an object", open_with("skeleton", json{{"joints", json::array({1})}}), "joint 0"},
      {"no name", skeleton_with([](json& j) { j.erase("name"); }), "name"},
      {"empty name", skeleton_with([](json& j) { j["name"] = ""; }), "name"},
      {"name not a string", skeleton_with([](json& j) { j["name"] = 7; }), "name"},
      {"parent is itself", skeleton_with([](json& j) { j["parent"] = 1; }), "parent"},
      {"parent later", skeleton_with([](json& j) { j["parent"] = 5; }), "parent"},
      {"parent below -1", skeleton_with([](json& j) { j["parent"] = -2; }), "parent"},
      {"parent fractional", skeleton_with([](json& j) { j["parent"] = 0.5; }), "parent"},
      {"parent a string", skeleton_with([](json& j) { j["parent"] = "Hips"; }), "parent"},
      {"translation of 2", skeleton_with([](json& j) { j["translation"] = {0, 1}; }), "translation"},
      {"translation of 4", skeleton_with([](json& j) { j["translation"] = {0, 1, 0, 0}; }),
       "translation"},
      {"translation not numbers", skeleton_with([](json& j) { j["translation"] = {0, "1", 0}; }),
       "translation"},
      {"translation an object", skeleton_with([](json& j) { j["translation"] = {{"x", 0}}; }),
       "translation"},
      {"rotation of 3", skeleton_with([](json& j) { j["rotation"] = {0, 0, 0}; }), "rotation"},
      {"rotation of 5", skeleton_with([](json& j) { j["rotation"] = {0, 0, 0, 1, 0}; }), "rotation"},
      {"zero quaternion", skeleton_with([](json& j) { j["rotation"] = {0, 0, 0, 0}; }), "rotation"},
      {"duplicate name", skeleton_with([](json& j) { j["name"] = "Hips"; }), "Hips"},
  };
  json too_many = json::array();
  for (int k = 0; k < 1025; ++k) too_many.push_back({{"name", "j" + std::to_string(k)}, {"parent", k - 1}});
  cases.push_back({"1025 joints", open_with("skeleton", json{{"joints", too_many}}), "1024"});
  for (const Case& c : cases) {
    const auto [code, message] = open_error(c.open);
    EXPECT_EQ(code, "bad_message") << c.what;
    EXPECT_THAT(message, HasSubstr(c.expected)) << c.what;
  }
  // The joint is named in the message.
  EXPECT_THAT(open_error(skeleton_with([](json& j) { j["rotation"] = {0, 0, 0, 0}; })).second,
              HasSubstr("joint 1"));
}

// --- server messages ---

TEST(FrameJson, ParsesBackWithEveryValue) {
  const double fps = 30.0;
  const LiveFrame frame = sample_frame(65, "hello \"quoted\"");
  const json m = json::parse(frame_json(frame, fps));
  EXPECT_EQ(m.at("type"), "frame");
  EXPECT_EQ(m.at("i"), 37);
  EXPECT_NEAR(m.at("t").get<double>(), 37.0 / fps, 1e-12);
  ASSERT_EQ(m.at("face").size(), static_cast<std::size_t>(face::kBlendShapeCount));
  ASSERT_EQ(m.at("face").size(), 52u);
  for (std::size_t k = 0; k < 52; ++k)
    EXPECT_NEAR(m["face"][k].get<double>(), frame.face[k], kJsonRounding) << k;
  ASSERT_EQ(m.at("head").size(), 9u);
  for (std::size_t k = 0; k < 9; ++k)
    EXPECT_NEAR(m["head"][k].get<double>(), frame.head[k], kJsonRounding) << k;
  ASSERT_EQ(m.at("root").size(), 3u);
  for (std::size_t k = 0; k < 3; ++k)
    EXPECT_NEAR(m["root"][k].get<double>(), frame.root[k], kJsonRounding) << k;
  ASSERT_EQ(m.at("joints").size(), 65u);
  for (std::size_t j = 0; j < 65; ++j) {
    ASSERT_EQ(m["joints"][j].size(), 4u);
    for (std::size_t k = 0; k < 4; ++k)
      EXPECT_NEAR(m["joints"][j][k].get<double>(), frame.joints[j][k], kJsonRounding);
  }
  EXPECT_EQ(m.at("utterance"), "hello \"quoted\"");

  EXPECT_FALSE(m.contains("targets"));  // only with morph targets
  LiveFrame with_targets = frame;
  with_targets.targets = {0.5f, 0.0f, 1.0f};
  EXPECT_EQ(json::parse(frame_json(with_targets, fps)).at("targets"), json({0.5, 0.0, 1.0}));

  // Idle: utterance null.
  EXPECT_TRUE(json::parse(frame_json(sample_frame(3, ""), fps)).at("utterance").is_null());
  // Another frame rate: t = i / fps.
  EXPECT_NEAR(json::parse(frame_json(frame, 24.0)).at("t").get<double>(), 37.0 / 24.0, 1e-12);
}

TEST(FrameJson, StaysValidJsonForAnyValue) {
  LiveFrame frame = sample_frame(2, "u\xff");  // invalid UTF-8 in the id is replaced
  frame.face[0] = std::numeric_limits<float>::quiet_NaN();
  frame.face[1] = std::numeric_limits<float>::infinity();
  frame.head[0] = -std::numeric_limits<float>::infinity();
  frame.face[2] = -0.0f;
  frame.face[3] = 1e-7f;    // rounds to 0
  frame.face[4] = -1e-7f;   // rounds to 0, not -0
  frame.root[0] = 1234.5678f;
  json m;
  ASSERT_NO_THROW(m = json::parse(frame_json(frame, 30.0)));
  EXPECT_EQ(m["face"][0].get<double>(), 0.0);
  EXPECT_EQ(m["face"][1].get<double>(), 0.0);
  EXPECT_EQ(m["head"][0].get<double>(), 0.0);
  EXPECT_EQ(m["face"][2].get<double>(), 0.0);
  EXPECT_EQ(m["face"][3].get<double>(), 0.0);
  EXPECT_EQ(m["face"][4].get<double>(), 0.0);
  EXPECT_NEAR(m["root"][0].get<double>(), 1234.5678, 1e-3);
  EXPECT_TRUE(m.at("utterance").is_string());
}

// Enable once append_float (protocol.cpp) checks the value after scaling: a finite value above
// about 3.4e34 overflows value * 1e4f to inf and is written as "inf", which is not JSON.
TEST(FrameJson, StaysValidJsonForHugeFiniteValues) {
  LiveFrame frame = sample_frame(1, "");
  frame.root[0] = std::numeric_limits<float>::max();
  frame.root[1] = -1e35f;
  EXPECT_NO_THROW(json::parse(frame_json(frame, 30.0))) << frame_json(frame, 30.0);
}

TEST(FrameBinary, Layout) {
  const double fps = 30.0;
  for (std::size_t joints : {std::size_t{0}, std::size_t{1}, std::size_t{65}}) {
    for (std::size_t targets : {std::size_t{0}, std::size_t{3}}) {
      for (const std::string utterance : {"", "u1"}) {
        LiveFrame frame = sample_frame(joints, utterance);
        for (std::size_t k = 0; k < targets; ++k) frame.targets.push_back(0.25f * static_cast<float>(k));
        const std::string bytes = frame_binary(frame, fps);
        // 30 header bytes, then f32 face[52] head[9] root[3] joints[n][4] targets[m].
        const std::size_t header = 4 + 2 + 2 + 4 + 8 + 2 + 2 + 2 + 2 + 2;
        ASSERT_EQ(bytes.size(), header + 4 * (52 + 9 + 3 + 4 * joints + targets)) << joints;
        EXPECT_EQ(bytes.substr(0, 4), "OFRM");
        EXPECT_EQ(read_at<std::uint16_t>(bytes, 4), 1);  // version
        EXPECT_EQ(read_at<std::uint16_t>(bytes, 6), 1);  // kind: frame
        EXPECT_EQ(read_at<std::uint32_t>(bytes, 8), 37u);
        EXPECT_DOUBLE_EQ(read_at<double>(bytes, 12), 37.0 / fps);
        EXPECT_EQ(read_at<std::uint16_t>(bytes, 20), 52);
        EXPECT_EQ(read_at<std::uint16_t>(bytes, 22), 9);
        EXPECT_EQ(read_at<std::uint16_t>(bytes, 24), joints);
        EXPECT_EQ(read_at<std::uint16_t>(bytes, 26), utterance.empty() ? 0 : 1);  // speaking
        EXPECT_EQ(read_at<std::uint16_t>(bytes, 28), targets);
        std::size_t at = header;
        for (std::size_t k = 0; k < 52; ++k, at += 4) EXPECT_EQ(read_at<float>(bytes, at), frame.face[k]);
        for (std::size_t k = 0; k < 9; ++k, at += 4) EXPECT_EQ(read_at<float>(bytes, at), frame.head[k]);
        for (std::size_t k = 0; k < 3; ++k, at += 4) EXPECT_EQ(read_at<float>(bytes, at), frame.root[k]);
        for (std::size_t j = 0; j < joints; ++j)
          for (std::size_t k = 0; k < 4; ++k, at += 4)
            EXPECT_EQ(read_at<float>(bytes, at), frame.joints[j][k]);
        for (std::size_t k = 0; k < targets; ++k, at += 4)
          EXPECT_EQ(read_at<float>(bytes, at), frame.targets[k]);
        EXPECT_EQ(at, bytes.size());
      }
    }
  }
}

LiveAudio sample_audio(std::size_t samples) {
  LiveAudio audio;
  audio.utterance = "hello";
  audio.time = 1.2666666666666666;
  audio.sample_rate = audio::kInternalSampleRate;
  for (std::size_t i = 0; i < samples; ++i)
    audio.pcm.push_back(static_cast<std::int16_t>(
        i % 3 == 0 ? 32767 : i % 3 == 1 ? -32768 : static_cast<int>(i * 37 % 65536) - 32768));
  return audio;
}

TEST(AudioJson, Base64RoundTrip) {
  for (std::size_t samples : {std::size_t{0}, std::size_t{1}, std::size_t{2}, std::size_t{3},
                              std::size_t{2205}}) {
    const LiveAudio audio = sample_audio(samples);
    const json m = json::parse(audio_json(audio));
    EXPECT_EQ(m.at("type"), "audio");
    EXPECT_EQ(m.at("utterance"), "hello");
    EXPECT_DOUBLE_EQ(m.at("t").get<double>(), audio.time);
    EXPECT_EQ(m.at("sample_rate"), audio::kInternalSampleRate);
    const std::string pcm = m.at("pcm").get<std::string>();
    EXPECT_EQ(pcm.size(), (samples * 2 + 2) / 3 * 4);
    const std::vector<std::uint8_t> bytes = unbase64(pcm);
    ASSERT_EQ(bytes.size(), samples * 2);
    for (std::size_t i = 0; i < samples; ++i) {
      // Little-endian signed 16-bit.
      const auto s = static_cast<std::int16_t>(bytes[2 * i] | (bytes[2 * i + 1] << 8));
      ASSERT_EQ(s, audio.pcm[i]) << i;
    }
  }
}

TEST(AudioBinary, Layout) {
  const LiveAudio audio = sample_audio(5);
  const std::string bytes = audio_binary(audio);
  ASSERT_EQ(bytes.size(), 4 + 2 + 2 + 4 + 8 + 4 + 2 * 5u);
  EXPECT_EQ(bytes.substr(0, 4), "OFRM");
  EXPECT_EQ(read_at<std::uint16_t>(bytes, 4), 1);
  EXPECT_EQ(read_at<std::uint16_t>(bytes, 6), 2);  // kind: audio
  EXPECT_EQ(read_at<std::uint32_t>(bytes, 8), static_cast<std::uint32_t>(audio::kInternalSampleRate));
  EXPECT_DOUBLE_EQ(read_at<double>(bytes, 12), audio.time);
  EXPECT_EQ(read_at<std::uint32_t>(bytes, 20), 5u);
  for (std::size_t i = 0; i < 5; ++i) EXPECT_EQ(read_at<std::int16_t>(bytes, 24 + 2 * i), audio.pcm[i]);
}

TEST(Base64, KnownVectors) {
  // RFC 4648, section 10.
  auto encode = [](std::string_view s) {
    return base64(reinterpret_cast<const std::uint8_t*>(s.data()), s.size());
  };
  EXPECT_EQ(encode(""), "");
  EXPECT_EQ(encode("f"), "Zg==");
  EXPECT_EQ(encode("fo"), "Zm8=");
  EXPECT_EQ(encode("foo"), "Zm9v");
  EXPECT_EQ(encode("foob"), "Zm9vYg==");
  EXPECT_EQ(encode("fooba"), "Zm9vYmE=");
  EXPECT_EQ(encode("foobar"), "Zm9vYmFy");
  // Every digit, the two last ones included.
  const std::uint8_t high[] = {0xFB, 0xFF, 0xBF, 0x00, 0x10, 0x83};
  EXPECT_EQ(base64(high, sizeof high), "+/+/ABCD");
  const std::uint8_t zeros[] = {0, 0, 0};
  EXPECT_EQ(base64(zeros, 3), "AAAA");
  EXPECT_EQ(base64(nullptr, 0), "");
}

TEST(EventJson, Fields) {
  const json queued = json::parse(event_json({"u1", "queued", 1.25, 0.0, ""}));
  EXPECT_EQ(queued.at("type"), "utterance");
  EXPECT_EQ(queued.at("id"), "u1");
  EXPECT_EQ(queued.at("event"), "queued");
  EXPECT_DOUBLE_EQ(queued.at("t").get<double>(), 1.25);
  EXPECT_FALSE(queued.contains("message"));
  const json failed = json::parse(event_json({"u2", "failed", 2.0, 0.0, "tts: no voice \"xx\""}));
  EXPECT_EQ(failed.at("event"), "failed");
  EXPECT_EQ(failed.at("message"), "tts: no voice \"xx\"");
  const json finished = json::parse(event_json({"u3", "finished", 3.0, 1.5, ""}));
  EXPECT_DOUBLE_EQ(finished.at("duration").get<double>(), 1.5);
}

TEST(ErrorJson, Fields) {
  const json m = json::parse(error_json("bad_json", "the message is not valid \"JSON\" \xff"));
  EXPECT_EQ(m.at("type"), "error");
  EXPECT_EQ(m.at("code"), "bad_json");
  EXPECT_THAT(m.at("message").get<std::string>(), HasSubstr("not valid \"JSON\""));
}

}  // namespace
}  // namespace orate::server
