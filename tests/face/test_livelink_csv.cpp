#include <gtest/gtest.h>

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <string>
#include <vector>

#include "orate/core/error.hpp"
#include "orate/core/file.hpp"
#include "orate/face/livelink_csv.hpp"
#include "test_data.hpp"

namespace orate::face {
namespace {

// The CSV writes ten decimals; a float read back from them is this close to the original.
constexpr float kRoundTripTolerance = 1e-7f;
// Timecodes keep thousandths of a 60 fps frame.
constexpr double kTimecodeResolution = 1.0 / 60000.0;

std::string header(bool rotations = true) {
  std::string out = "Timecode,BlendShapeCount";
  for (BlendShape s : all_blend_shapes()) out += "," + livelink_name(s);
  if (rotations)
    for (Rotation r : all_rotations()) out += "," + livelink_name(r);
  return out;
}

std::string row(const std::string& timecode, float value = 0.25f, bool rotations = true) {
  int count = kBlendShapeCount + (rotations ? kRotationCount : 0);
  std::string out = fmt::format("{},{}", timecode, count);
  for (int i = 0; i < count; ++i) out += fmt::format(",{:.4f}", value);
  return out;
}

std::string csv(const std::vector<std::string>& lines) {
  std::string out;
  for (const auto& line : lines) out += line + "\n";
  return out;
}

// Replaces field `column` (0-based) of a CSV line.
std::string with_field(const std::string& line, std::size_t column, const std::string& value) {
  std::vector<std::string> fields;
  std::size_t begin = 0;
  while (true) {
    auto comma = line.find(',', begin);
    fields.push_back(line.substr(begin, comma == std::string::npos ? std::string::npos : comma - begin));
    if (comma == std::string::npos) break;
    begin = comma + 1;
  }
  fields.at(column) = value;
  std::string out = fields[0];
  for (std::size_t i = 1; i < fields.size(); ++i) out += "," + fields[i];
  return out;
}

std::string without_field(const std::string& line, std::size_t column) {
  auto marked = with_field(line, column, "\x01");
  auto at = marked.find(",\x01");
  return marked.erase(at, 2);
}

TEST(Timecode, FormatsAndParses) {
  constexpr double kFirstRow = 13 * 3600 + 13 * 60 + 4 + 31.652 / 60.0;
  EXPECT_EQ(format_timecode(kFirstRow, 60), "13:13:04:31.652");
  EXPECT_NEAR(parse_timecode("13:13:04:31.652", 60), kFirstRow, 1e-9);
  EXPECT_EQ(format_timecode(0.0, 60), "00:00:00:00.000");
  // Rounding to the last thousandth of a frame carries into the next second.
  EXPECT_EQ(format_timecode(1.0 - 1e-7, 60), "00:00:01:00.000");
  EXPECT_EQ(format_timecode(3600.5, 30), "01:00:00:15.000");
  EXPECT_EQ(format_timecode(24 * 3600.0 + 1.0, 60), "00:00:01:00.000");  // time of day
  EXPECT_THROW(parse_timecode("13:13:04", 60), Error);
  EXPECT_THROW(parse_timecode("13:13:04:60.000", 60), Error);
  EXPECT_THROW(parse_timecode("24:00:00:00.000", 60), Error);
  EXPECT_THROW(parse_timecode("13:13:4x:00.000", 60), Error);
  EXPECT_THROW(format_timecode(-1.0, 60), Error);
}

TEST(LiveLinkCsv, ReadsTheShippedCapture) {
  auto file = test::data_file("face/livelink/alex_rom_3.csv");
  if (file.empty()) GTEST_SKIP() << "shared data not available";
  auto track = read_livelink_csv(file);
  EXPECT_NO_THROW(check_face_track(track));
  EXPECT_DOUBLE_EQ(track.fps, 30.0);
  // 4030 rows over 134.38 s: a few dropped frames are filled in.
  EXPECT_GE(track.frame_count, 4030);
  EXPECT_LE(track.frame_count, 4040);
  EXPECT_NEAR(track.start_time, 13 * 3600 + 13 * 60 + 4 + 31.652 / 60.0, 1e-9);
  ASSERT_TRUE(track.has_rotations());
  EXPECT_NEAR(track.at(0, BlendShape::eyeBlinkLeft), 0.1236470118f, kRoundTripTolerance);
  EXPECT_NEAR(track.at(0, BlendShape::jawOpen), 0.0190581698f, kRoundTripTolerance);
  EXPECT_NEAR(track.at(0, BlendShape::tongueOut), 0.0000695316f, kRoundTripTolerance);
  EXPECT_NEAR(track.at(0, Rotation::leftEyePitch), 0.1712819338f, kRoundTripTolerance);
  // A range-of-motion take: the jaw opens wide at some point, the eyes look around.
  auto jaw = track.curve(BlendShape::jawOpen);
  EXPECT_GT(*std::max_element(jaw.begin(), jaw.end()), 0.5f);
  float min_yaw = 0, max_yaw = 0;
  for (int f = 0; f < track.frame_count; ++f) {
    min_yaw = std::min(min_yaw, track.at(f, Rotation::leftEyeYaw));
    max_yaw = std::max(max_yaw, track.at(f, Rotation::leftEyeYaw));
  }
  EXPECT_LT(min_yaw, -0.5f);
  EXPECT_GT(max_yaw, 0.5f);
}

TEST(LiveLinkCsv, CaptureRoundTripsThroughWrite) {
  auto file = test::data_file("face/livelink/alex_rom_3.csv");
  if (file.empty()) GTEST_SKIP() << "shared data not available";
  auto original = read_livelink_csv(file);
  auto out = test::temp_dir("face_csv") / "roundtrip.csv";
  write_livelink_csv(out, original);
  auto again = read_livelink_csv(out);
  ASSERT_EQ(again.frame_count, original.frame_count);
  EXPECT_DOUBLE_EQ(again.fps, original.fps);
  EXPECT_NEAR(again.start_time, original.start_time, kTimecodeResolution);
  ASSERT_EQ(again.weights.size(), original.weights.size());
  ASSERT_EQ(again.rotations.size(), original.rotations.size());
  for (std::size_t i = 0; i < original.weights.size(); ++i)
    ASSERT_NEAR(again.weights[i], original.weights[i], kRoundTripTolerance) << "value " << i;
  for (std::size_t i = 0; i < original.rotations.size(); ++i)
    ASSERT_NEAR(again.rotations[i], original.rotations[i], kRoundTripTolerance) << "rotation " << i;
}

TEST(LiveLinkCsv, SyntheticTrackRoundTripsWithAndWithoutRotations) {
  auto track = FaceTrack::neutral(30.0, 45, false, 2.5);
  for (int f = 0; f < track.frame_count; ++f)
    for (BlendShape s : all_blend_shapes())
      track.set(f, s, static_cast<float>(0.5 + 0.5 * std::sin(0.1 * f + index(s))));
  auto dir = test::temp_dir("face_csv_synthetic");
  for (bool rotations : {true, false}) {
    LiveLinkOptions options;
    options.write_rotations = rotations;
    auto path = dir / (rotations ? "with.csv" : "without.csv");
    write_livelink_csv(path, track, options);
    auto text = read_text_file(path, 1 << 24);
    EXPECT_EQ(text.substr(0, text.find('\n')), header(rotations));
    auto again = read_livelink_csv(path);
    EXPECT_EQ(again.has_rotations(), rotations);
    ASSERT_EQ(again.frame_count, track.frame_count);
    EXPECT_DOUBLE_EQ(again.fps, 30.0);
    EXPECT_NEAR(again.start_time, 2.5, kTimecodeResolution);
    for (std::size_t i = 0; i < track.weights.size(); ++i)
      ASSERT_NEAR(again.weights[i], track.weights[i], kRoundTripTolerance);
  }
}

TEST(LiveLinkCsv, ColumnsInAnyOrderAndCase) {
  // Swap two columns in the header only: values follow their header names.
  auto h = with_field(with_field(header(false), 19, "MouthClose"), 20, "jawopen");
  auto r = with_field(with_field(row("00:00:01:00.000", 0.0f, false), 19, "0.7"), 20, "0.2");
  auto track = parse_livelink_csv(csv({h, r}), "swapped.csv");
  EXPECT_NEAR(track.at(0, BlendShape::jawOpen), 0.2f, kRoundTripTolerance);
  EXPECT_NEAR(track.at(0, BlendShape::mouthClose), 0.7f, kRoundTripTolerance);
}

TEST(LiveLinkCsv, DroppedFramesAreInterpolatedAndWeightsClamped) {
  auto text = csv({header(), row("00:00:01:00.000", 0.1f), row("00:00:01:02.000", 0.2f),
                   row("00:00:01:06.000", 0.6f), row("00:00:01:08.000", 1.02f)});
  auto track = parse_livelink_csv(text, "gap.csv");
  EXPECT_DOUBLE_EQ(track.fps, 30.0);  // the median interval: 2 frames of a 60 fps timecode
  ASSERT_EQ(track.frame_count, 5);
  EXPECT_NEAR(track.at(0, BlendShape::jawOpen), 0.1f, kRoundTripTolerance);
  EXPECT_NEAR(track.at(1, BlendShape::jawOpen), 0.2f, kRoundTripTolerance);
  EXPECT_NEAR(track.at(2, BlendShape::jawOpen), 0.4f, kRoundTripTolerance);  // filled
  EXPECT_NEAR(track.at(3, BlendShape::jawOpen), 0.6f, kRoundTripTolerance);
  EXPECT_NEAR(track.at(4, BlendShape::jawOpen), 1.0f, kRoundTripTolerance);  // clamped
  EXPECT_NEAR(track.at(4, Rotation::headYaw), 1.02f, kRoundTripTolerance);  // rotations kept
}

TEST(LiveLinkCsv, InfersTheTimecodeRateWhenAsked) {
  auto text = csv({header(), row("00:00:01:00.000"), row("00:00:01:01.000"),
                   row("00:00:01:02.000")});
  LiveLinkOptions options;
  options.timecode_fps = 0;  // largest frame 2: the smallest standard rate above it is 24
  auto track = parse_livelink_csv(text, "infer.csv", options);
  EXPECT_DOUBLE_EQ(track.fps, 24.0);
  EXPECT_EQ(track.frame_count, 3);
}

struct BadCsv {
  const char* what;
  std::string text;
  std::string message;  // expected in the error, after "bad.csv: "
};

std::vector<BadCsv> bad_inputs() {
  const auto good = row("13:13:04:31.652");
  const auto next = row("13:13:04:33.651");
  const auto h = header();
  // Column index of JawOpen in a line: Timecode, BlendShapeCount, then the shapes.
  const std::size_t jaw = 2 + static_cast<std::size_t>(index(BlendShape::jawOpen));
  const std::size_t close = 2 + static_cast<std::size_t>(index(BlendShape::mouthClose));
  const std::size_t head_pitch = 2 + kBlendShapeCount + 1;
  return {
      {"empty file", "", "empty file"},
      {"blank lines only", "\n\r\n  \n", "empty file"},
      {"header only", csv({h}), "no frames after the header"},
      {"not a header", csv({"hello,world", good}), "line 1: first column is 'hello'"},
      {"missing column", csv({without_field(h, close), without_field(good, close)}),
       "line 1: missing column MouthClose"},
      {"unknown column", csv({h + ",Foo", good + ",0.1"}), "line 1: unknown column 'Foo'"},
      {"duplicate column", csv({with_field(h, close, "JawOpen"), good}),
       "line 1: column JawOpen appears twice"},
      {"partial rotations", csv({without_field(h, head_pitch), without_field(good, head_pitch)}),
       "missing column HeadPitch (the rotations come all nine or none)"},
      {"extra value", csv({h, good, next + ",0.5"}),
       "line 3: 64 fields, but the header has 63 columns (extra values)"},
      {"missing value", csv({h, without_field(good, jaw)}),
       "line 2: 62 fields, but the header has 63 columns (missing values)"},
      {"short timecode", csv({h, with_field(good, 0, "13:13:04")}),
       "line 2: bad timecode '13:13:04'"},
      {"minute out of range", csv({h, with_field(good, 0, "13:61:04:31.652")}),
       "line 2: bad timecode '13:61:04:31.652'"},
      {"letters in timecode", csv({h, with_field(good, 0, "13:13:O4:31.652")}),
       "line 2: bad timecode"},
      {"frame beyond the rate", csv({h, with_field(good, 0, "13:13:04:60.000")}),
       "line 2: bad timecode: frame 60 is not below the timecode rate 60"},
      {"time going backwards", csv({h, next, good}), "line 3: timecode 13:13:04:31.652 is not after"},
      {"repeated timecode", csv({h, good, good}), "line 3: timecode 13:13:04:31.652 is not after"},
      {"jump in time", csv({h, good, with_field(good, 0, "13:13:09:31.652")}),
       "line 3: timecode jumps 5.000 s"},
      {"non-numeric value", csv({h, good, with_field(next, jaw, "abc")}),
       "line 3, column JawOpen: 'abc' is not a number"},
      {"empty value", csv({h, with_field(good, jaw, "")}),
       "line 2, column JawOpen: '' is not a number"},
      {"number with junk", csv({h, with_field(good, jaw, "0.5x")}),
       "line 2, column JawOpen: '0.5x' is not a number"},
      {"not finite", csv({h, with_field(good, jaw, "nan")}),
       "line 2, column JawOpen: 'nan' is not a finite number"},
      {"wrong BlendShapeCount", csv({h, with_field(good, 1, "52")}),
       "line 2: BlendShapeCount is 52, but the header has 61 value columns"},
      {"fractional BlendShapeCount", csv({h, with_field(good, 1, "61.5")}),
       "line 2: BlendShapeCount '61.5' is not a whole number"},
  };
}

TEST(LiveLinkCsv, BadInputIsRefusedWithFileAndLine) {
  for (const auto& bad : bad_inputs()) {
    try {
      parse_livelink_csv(bad.text, "bad.csv");
      ADD_FAILURE() << bad.what << ": accepted";
    } catch (const Error& e) {
      std::string message = e.what();
      EXPECT_EQ(message.rfind("bad.csv: ", 0), 0u) << bad.what << ": " << message;
      EXPECT_NE(message.find(bad.message), std::string::npos)
          << bad.what << ": got '" << message << "', expected '" << bad.message << "'";
      EXPECT_EQ(message.find('\n'), std::string::npos) << bad.what << ": not one line";
    }
  }
}

TEST(LiveLinkCsv, FileErrorsNameThePath) {
  auto dir = test::temp_dir("face_csv_errors");
  try {
    read_livelink_csv(dir / "missing.csv");
    FAIL() << "a missing file was read";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("missing.csv"), std::string::npos) << e.what();
  }
  write_text_file(dir / "empty.csv", "");
  try {
    read_livelink_csv(dir / "empty.csv");
    FAIL() << "an empty file was read";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("empty.csv: empty file"), std::string::npos) << e.what();
  }
  auto negative = FaceTrack::neutral(30.0, 2, false, -1.0);
  EXPECT_THROW(write_livelink_csv(dir / "negative.csv", negative), Error);
  EXPECT_FALSE(std::filesystem::exists(dir / "negative.csv"));
  EXPECT_THROW(write_livelink_csv(dir / "no-such-dir" / "x.csv", FaceTrack::neutral(30.0, 2)), Error);
}

}  // namespace
}  // namespace orate::face
