#include <gtest/gtest.h>

#include <fstream>
#include <regex>

#include "motion_test_support.hpp"
#include "orate/core/error.hpp"
#include "orate/motion/bvh.hpp"
#include "test_data.hpp"

namespace orate::motion {
namespace {

constexpr double kAngleToleranceDegrees = 1e-4;  // 6 decimals of degrees, through Euler and back
constexpr double kLengthTolerance = 1e-5;        // 6 decimals of the file's unit

// Line numbers of kSmall matter to the error tests below.
const std::string kSmall =
    "HIERARCHY\n"                                                                 // 1
    "ROOT Hips\n"                                                                 // 2
    "{\n"                                                                         // 3
    "  OFFSET 0 90 0\n"                                                           // 4
    "  CHANNELS 6 Xposition Yposition Zposition Zrotation Xrotation Yrotation\n"  // 5
    "  JOINT Spine\n"                                                             // 6
    "  {\n"                                                                       // 7
    "    OFFSET 0 10 0\n"                                                         // 8
    "    CHANNELS 3 Zrotation Xrotation Yrotation\n"                              // 9
    "    End Site\n"                                                              // 10
    "    {\n"                                                                     // 11
    "      OFFSET 0 10 0\n"                                                       // 12
    "    }\n"                                                                     // 13
    "  }\n"                                                                       // 14
    "}\n"                                                                         // 15
    "MOTION\n"                                                                    // 16
    "Frames: 2\n"                                                                 // 17
    "Frame Time: 0.0333333\n"                                                     // 18
    "0 90 0 0 0 0 10 20 30\n"                                                     // 19
    "1 91 2 5 -5 3 15 25 35\n";                                                   // 20

std::string replace(std::string text, const std::string& from, const std::string& to) {
  const auto at = text.find(from);
  EXPECT_NE(at, std::string::npos) << from;
  if (at != std::string::npos) text.replace(at, from.size(), to);
  return text;
}

double rotation_error(const Clip& a, const Clip& b) {
  double worst = 0.0;
  for (int f = 0; f < a.frame_count(); ++f) {
    for (int j = 0; j < a.skeleton.size(); ++j) {
      const int k = b.skeleton.index_of(a.skeleton.joint(j).name);
      worst = std::max(worst, angle_between_degrees(a.frames[f].rotations[j], b.frames[f].rotations[k]));
    }
  }
  return worst;
}

double translation_error(const Clip& a, const Clip& b) {
  double worst = 0.0;
  for (int f = 0; f < a.frame_count(); ++f) {
    for (int j = 0; j < a.skeleton.size(); ++j) {
      const int k = b.skeleton.index_of(a.skeleton.joint(j).name);
      worst = std::max(worst, (a.frames[f].translations[j] - b.frames[f].translations[k]).norm());
    }
  }
  return worst;
}

TEST(BvhRead, SmallFile) {
  const Clip clip = parse_bvh(kSmall, "small.bvh");
  ASSERT_EQ(clip.skeleton.size(), 2);
  EXPECT_EQ(clip.frame_count(), 2);
  EXPECT_DOUBLE_EQ(clip.frame_rate, 30.0);
  EXPECT_NEAR(clip.duration(), 2.0 / 30.0, 1e-12);
  const Joint& spine = clip.skeleton.joint(1);
  EXPECT_EQ(spine.name, "Spine");
  EXPECT_EQ(spine.parent, 0);
  ASSERT_TRUE(spine.end_site.has_value());
  EXPECT_TRUE(spine.end_site->isApprox(Vec3(0, 10, 0)));
  // Position channels replace the offset; rotations compose in the listed order (Z X Y).
  EXPECT_TRUE(clip.frames[1].translations[0].isApprox(Vec3(1, 91, 2)));
  EXPECT_TRUE(clip.frames[1].translations[1].isApprox(Vec3(0, 10, 0)));
  const Quat expected = quat_from_euler_degrees({15, 25, 35}, {Axis::z, Axis::x, Axis::y});
  EXPECT_LT(angle_between_degrees(clip.frames[1].rotations[1], expected), 1e-9);
}

TEST(BvhRead, CrlfTabsAndSpacingVariants) {
  std::string odd = std::regex_replace(kSmall, std::regex("\n"), "\r\n");
  odd = std::regex_replace(odd, std::regex("  "), "\t");
  odd = replace(odd, "Frames: 2", "Frames:\t2");
  odd = replace(odd, "Frame Time: 0.0333333", "Frame Time:\t\t0.0333333 ");
  odd = replace(odd, "0 90 0 0 0 0 10 20 30", "0\t90  0 0 0 0 +10 2.0e1 30 ");
  odd = "\xEF\xBB\xBF" + odd;  // byte-order mark
  const Clip a = parse_bvh(kSmall, "lf.bvh");
  const Clip b = parse_bvh(odd, "crlf.bvh");
  ASSERT_EQ(b.skeleton.size(), 2);
  EXPECT_EQ(b.skeleton.joint(1).name, "Spine");  // no stray '\r' in names
  EXPECT_LT(rotation_error(a, b), 1e-12);
  EXPECT_LT(translation_error(a, b), 1e-12);
}

TEST(BvhRead, NamesWithNamespacesSpacesAndBracesOnTheNameLine) {
  std::string text = replace(kSmall, "ROOT Hips\n{", "ROOT mixamorig:Hips {");
  text = replace(text, "JOINT Spine", "JOINT Spine Lower");
  const Clip clip = parse_bvh(text, "names.bvh");
  EXPECT_EQ(clip.skeleton.joint(0).name, "mixamorig:Hips");
  EXPECT_EQ(clip.skeleton.joint(1).name, "Spine Lower");
}

TEST(BvhRead, AnyChannelLayoutAndRotationOnlyRoot) {
  const std::string text =
      "HIERARCHY\nROOT A\n{\nOFFSET 1 2 3\nCHANNELS 3 Yrotation Xrotation Zrotation\n"
      "JOINT B\n{\nOFFSET 0 1 0\nCHANNELS 6 Zrotation Yposition Xrotation Xposition Yrotation "
      "Zposition\nJOINT C\n{\nOFFSET 0 1 0\nCHANNELS 1 Xrotation\nEnd Site\n{\nOFFSET 0 1 0\n}\n}\n"
      "}\n}\nROOT Second\n{\nOFFSET 5 0 0\nCHANNELS 0\n}\n"
      "MOTION\nFrames: 1\nFrame Time: 0.008333333\n10 20 30 40 7 50 8 60 9 70\n";
  const Clip clip = parse_bvh(text, "layout.bvh");
  ASSERT_EQ(clip.skeleton.size(), 4);
  EXPECT_DOUBLE_EQ(clip.frame_rate, 120.0);
  EXPECT_EQ(clip.skeleton.joint(3).parent, -1);
  const Pose& pose = clip.frames[0];
  EXPECT_TRUE(pose.translations[0].isApprox(Vec3(1, 2, 3)));  // no position channels: offset
  EXPECT_LT(angle_between_degrees(pose.rotations[0],
                                  quat_from_euler_degrees({10, 20, 30}, {Axis::y, Axis::x, Axis::z})),
            1e-9);
  EXPECT_TRUE(pose.translations[1].isApprox(Vec3(8, 7, 9)));
  EXPECT_LT(angle_between_degrees(pose.rotations[1],
                                  quat_from_euler_degrees({40, 50, 60}, {Axis::z, Axis::x, Axis::y})),
            1e-9);
  EXPECT_LT(angle_between_degrees(pose.rotations[2],
                                  Quat(Eigen::AngleAxisd(70 * std::numbers::pi / 180, Vec3::UnitX()))),
            1e-9);
}

TEST(BvhRead, LengthScaleConvertsUnits) {
  const Clip clip = parse_bvh(kSmall, "small.bvh", {.length_scale = 0.01});
  EXPECT_TRUE(clip.skeleton.joint(0).offset.isApprox(Vec3(0, 0.9, 0)));
  EXPECT_TRUE(clip.skeleton.joint(1).end_site->isApprox(Vec3(0, 0.1, 0)));
  EXPECT_TRUE(clip.frames[1].translations[0].isApprox(Vec3(0.01, 0.91, 0.02)));
  EXPECT_THROW(parse_bvh(kSmall, "small.bvh", {.length_scale = 0.0}), orate::Error);
}

TEST(BvhRead, ExtraFramesAreIgnored) {
  const Clip clip = parse_bvh(kSmall + "2 92 2 0 0 0 0 0 0\n", "extra.bvh");
  EXPECT_EQ(clip.frame_count(), 2);
}

struct BadInput {
  const char* what;
  std::string text;
  std::string message;  // expected in the error, after "bad.bvh:"
};

TEST(BvhRead, BadInputsNameFileLineAndProblem) {
  const std::vector<BadInput> cases = {
      {"truncated MOTION block", replace(kSmall, "Frames: 2", "Frames: 3"),
       "20: MOTION block ends after 2 of the 3 frames"},
      {"truncated inside a frame", kSmall.substr(0, kSmall.size() - 8),
       "20: frame 1 has 7 values, but the HIERARCHY declares 9 channels"},
      {"wrong channel count", replace(kSmall, "0 90 0 0 0 0 10 20 30", "0 90 0 0 0 0 10 20"),
       "19: frame 0 has 8 values, but the HIERARCHY declares 9 channels"},
      {"too many values", replace(kSmall, "0 90 0 0 0 0 10 20 30", "0 90 0 0 0 0 10 20 30 40"),
       "19: frame 0 has 10 values"},
      {"NaN", replace(kSmall, "1 91 2 5 -5", "1 91 2 5 nan"),
       "20: frame 1: value 5 ('nan', Xrotation of joint 'Hips') is not a finite number"},
      {"infinity", replace(kSmall, "15 25 35", "15 inf 35"),
       "20: frame 1: value 8 ('inf', Xrotation of joint 'Spine') is not a finite number"},
      {"not a number", replace(kSmall, "15 25 35", "15 x 35"),
       "20: frame 1: value 8 ('x', Xrotation of joint 'Spine') is not a number"},
      {"zero frames", replace(kSmall, "Frames: 2", "Frames: 0"), "17: 'Frames: 0': the clip has no frames"},
      {"frame count not a number", replace(kSmall, "Frames: 2", "Frames: two"),
       "17: 'Frames:' must be followed by a whole number, found 'two'"},
      {"zero frame time", replace(kSmall, "0.0333333", "0"),
       "18: Frame Time must be a positive number of seconds, found '0'"},
      {"negative frame time", replace(kSmall, "0.0333333", "-0.01"),
       "18: Frame Time must be a positive number"},
      {"unknown channel", replace(kSmall, "3 Zrotation Xrotation", "3 Wrotation Xrotation"),
       "9: 'Wrotation' is not a channel name (joint 'Spine' declares 3 channels, 0 found)"},
      {"fewer channel names than declared", replace(kSmall, "CHANNELS 3", "CHANNELS 4"),
       "10: 'End' is not a channel name (joint 'Spine' declares 4 channels, 3 found)"},
      {"channel count out of range", replace(kSmall, "CHANNELS 3", "CHANNELS 7"),
       "9: CHANNELS of 'Spine' must be a count from 0 to 6, found '7'"},
      {"channel listed twice", replace(kSmall, "Zrotation Xrotation Yrotation\n    End",
                                       "Zrotation Zrotation Yrotation\n    End"),
       "9: joint 'Spine' lists channel Zrotation twice"},
      {"missing closing brace", replace(kSmall, "  }\n}\nMOTION", "  }\nMOTION"),
       "15: 'MOTION' inside joint 'Hips' (missing '}')"},
      {"missing OFFSET", replace(kSmall, "    OFFSET 0 10 0\n    CHANNELS", "    CHANNELS"),
       "9: joint 'Spine' has no OFFSET before its children"},
      {"bad OFFSET", replace(kSmall, "OFFSET 0 90 0", "OFFSET 0 ninety 0"),
       "4: OFFSET of 'Hips' is 'ninety', not a number"},
      {"duplicate joint name", replace(kSmall, "JOINT Spine", "JOINT Hips"),
       "6: joint name 'Hips' is used twice"},
      {"no HIERARCHY", replace(kSmall, "HIERARCHY", "HIERARCHIE"),
       "1: expected 'HIERARCHY' at the start of a BVH file, found 'HIERARCHIE'"},
      {"no MOTION", kSmall.substr(0, kSmall.find("MOTION")), "16: file ends before the MOTION block"},
      {"empty file", "", "1: the file is empty"},
      {"blank file", " \r\n\t\n", "1: the file is empty"},
  };
  for (const BadInput& bad : cases) {
    try {
      parse_bvh(bad.text, "bad.bvh");
      ADD_FAILURE() << bad.what << ": no error";
    } catch (const orate::Error& e) {
      const std::string message = e.what();
      EXPECT_NE(message.find("bad.bvh:" + bad.message), std::string::npos)
          << bad.what << ": got \"" << message << "\"";
      EXPECT_EQ(message.find('\n'), std::string::npos) << bad.what << ": not one line";
    }
  }
}

TEST(BvhRead, MissingAndEmptyFiles) {
  const auto dir = orate::test::temp_dir("bvh_missing");
  try {
    read_bvh(dir / "absent.bvh");
    FAIL() << "no error";
  } catch (const orate::Error& e) {
    EXPECT_NE(std::string(e.what()).find("absent.bvh"), std::string::npos) << e.what();
  }
  { std::ofstream(dir / "empty.bvh"); }
  try {
    read_bvh(dir / "empty.bvh");
    FAIL() << "no error";
  } catch (const orate::Error& e) {
    EXPECT_NE(std::string(e.what()).find("empty.bvh"), std::string::npos) << e.what();
  }
  EXPECT_THROW(read_bvh(dir), orate::Error);  // a directory
}

// Gives every joint of a skeleton another channel layout, cycling through the six rotation
// orders and putting position channels first, last or not at all.
Skeleton with_varied_channels(const Skeleton& skeleton) {
  const std::array<std::array<Channel, 3>, 6> orders = {{
      {Channel::x_rotation, Channel::y_rotation, Channel::z_rotation},
      {Channel::x_rotation, Channel::z_rotation, Channel::y_rotation},
      {Channel::y_rotation, Channel::x_rotation, Channel::z_rotation},
      {Channel::y_rotation, Channel::z_rotation, Channel::x_rotation},
      {Channel::z_rotation, Channel::x_rotation, Channel::y_rotation},
      {Channel::z_rotation, Channel::y_rotation, Channel::x_rotation},
  }};
  Skeleton out;
  for (int j = 0; j < skeleton.size(); ++j) {
    Joint joint = skeleton.joint(j);
    const auto& order = orders[static_cast<std::size_t>(j) % orders.size()];
    joint.channels.assign(order.begin(), order.end());
    if (joint.parent < 0) {
      joint.channels.insert(joint.channels.begin(),
                            {Channel::z_position, Channel::x_position, Channel::y_position});
    } else if (j % 7 == 3) {
      joint.channels.insert(joint.channels.end(),
                            {Channel::x_position, Channel::y_position, Channel::z_position});
    }
    out.add_joint(joint);
  }
  return out;
}

TEST(BvhRoundTrip, WriteThenReadGivesTheSamePoses) {
  const Skeleton skeleton = with_varied_channels(test::make_mixamo_skeleton());
  // Large angles (up to 170 degrees) exercise wrapping and both Euler solutions.
  const Clip clip = test::make_wavy_clip(skeleton, skeleton.rest_pose(), 120, 60.0, 170.0);
  for (bool continuous : {true, false}) {
    const std::string text = format_bvh(clip, {.continuous_angles = continuous});
    const Clip back = parse_bvh(text, "roundtrip.bvh");
    ASSERT_EQ(back.skeleton.size(), skeleton.size());
    ASSERT_EQ(back.frame_count(), clip.frame_count());
    EXPECT_DOUBLE_EQ(back.frame_rate, 60.0);
    for (int j = 0; j < skeleton.size(); ++j) {
      const Joint& original = skeleton.joint(j);
      const Joint& read = back.skeleton.joint(back.skeleton.index_of(original.name));
      EXPECT_EQ(read.channels, original.channels) << original.name;
      EXPECT_LT((read.offset - original.offset).norm(), kLengthTolerance) << original.name;
      EXPECT_EQ(read.end_site.has_value(), original.end_site.has_value()) << original.name;
    }
    EXPECT_LT(rotation_error(clip, back), kAngleToleranceDegrees);
    EXPECT_LT(translation_error(clip, back), kLengthTolerance);
    // A second trip changes nothing more than the first.
    const Clip again = parse_bvh(format_bvh(back, {.continuous_angles = continuous}), "again.bvh");
    EXPECT_LT(rotation_error(back, again), kAngleToleranceDegrees);
  }
}

TEST(BvhRoundTrip, ContinuousAnglesDoNotJump) {
  Skeleton skeleton;
  skeleton.add_joint({.name = "Spinner", .channels = {Channel::z_rotation, Channel::x_rotation,
                                                      Channel::y_rotation}});
  Clip clip;
  clip.skeleton = skeleton;
  for (int f = 0; f < 100; ++f) {
    Pose pose = skeleton.rest_pose();
    pose.rotations[0] = quat_from_euler_degrees({f * 10.0, 20.0, 5.0}, {Axis::z, Axis::x, Axis::y});
    clip.frames.push_back(pose);
  }
  const Clip back = parse_bvh(format_bvh(clip), "spin.bvh");
  EXPECT_LT(rotation_error(clip, back), kAngleToleranceDegrees);
  const std::string text = format_bvh(clip);
  // The last frame's Z angle keeps counting (990 degrees) instead of wrapping to -90.
  EXPECT_NE(text.find("990.000000 20.000000 5.000000"), std::string::npos);
}

TEST(BvhWrite, WritesAtomicallyAndRefusesWhatItCannotStore) {
  const auto dir = orate::test::temp_dir("bvh_write");
  const Clip clip = parse_bvh(kSmall, "small.bvh");
  write_bvh(dir / "out.bvh", clip);
  const Clip back = read_bvh(dir / "out.bvh");
  EXPECT_LT(rotation_error(clip, back), kAngleToleranceDegrees);

  Clip rotating_without_channels = clip;
  Skeleton fixed;
  fixed.add_joint(clip.skeleton.joint(0));
  Joint spine = clip.skeleton.joint(1);
  spine.channels.clear();
  fixed.add_joint(spine);
  rotating_without_channels.skeleton = fixed;
  try {
    write_bvh(dir / "refused.bvh", rotating_without_channels);
    FAIL() << "no error";
  } catch (const orate::Error& e) {
    EXPECT_NE(std::string(e.what()).find("joint 'Spine' rotates"), std::string::npos) << e.what();
  }
  EXPECT_FALSE(std::filesystem::exists(dir / "refused.bvh"));
  Clip empty = clip;
  empty.frames.clear();
  EXPECT_THROW(format_bvh(empty), orate::Error);
  EXPECT_THROW(format_bvh(clip, {.decimals = 0}), orate::Error);
}

}  // namespace
}  // namespace orate::motion
