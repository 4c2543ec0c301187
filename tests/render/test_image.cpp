// PNG writing and PNG/JPEG loading: round trips in both row orders, and errors that name the file.
#include <gtest/gtest.h>

#include <algorithm>
#include <filesystem>
#include <fstream>
#include <vector>

#include "orate/core/error.hpp"
#include "orate/render/image.hpp"
#include "test_data.hpp"

namespace orate::render {
namespace {

namespace fs = std::filesystem;

// A 5x3 opaque test pattern (odd width: rows are not 4-byte multiples), rows top to bottom.
std::vector<std::uint8_t> pattern(int width, int height) {
  std::vector<std::uint8_t> rgba;
  for (int y = 0; y < height; ++y)
    for (int x = 0; x < width; ++x) {
      rgba.push_back(static_cast<std::uint8_t>(40 * x + 7));
      rgba.push_back(static_cast<std::uint8_t>(80 * y + 3));
      rgba.push_back(static_cast<std::uint8_t>((x * 31 + y * 57) % 256));
      rgba.push_back(255);
    }
  return rgba;
}

std::vector<std::uint8_t> flipped(const std::vector<std::uint8_t>& rgba, int width, int height) {
  std::vector<std::uint8_t> out(rgba.size());
  const std::size_t row = static_cast<std::size_t>(width) * 4;
  for (int y = 0; y < height; ++y)
    std::copy_n(&rgba[static_cast<std::size_t>(height - 1 - y) * row], row, &out[static_cast<std::size_t>(y) * row]);
  return out;
}

std::vector<std::string> entries(const fs::path& dir) {
  std::vector<std::string> names;
  for (const auto& entry : fs::directory_iterator(dir)) names.push_back(entry.path().filename().string());
  std::sort(names.begin(), names.end());
  return names;
}

TEST(Image, PngRoundTripsTopDownAndBottomUp) {
  const auto dir = test::temp_dir("image-roundtrip");
  const int width = 5, height = 3;
  const auto top_down = pattern(width, height);
  write_png(dir / "top.png", width, height, top_down, false);
  const Image a = load_image(dir / "top.png");
  EXPECT_EQ(a.width, width);
  EXPECT_EQ(a.height, height);
  EXPECT_EQ(a.rgba, top_down);

  // Bottom-up input (OpenGL's order) comes back top-down: the same picture.
  write_png(dir / "bottom.png", width, height, flipped(top_down, width, height), true);
  const Image b = load_image(dir / "bottom.png");
  EXPECT_EQ(b.width, width);
  EXPECT_EQ(b.height, height);
  EXPECT_EQ(b.rgba, top_down);
  // Nothing but the two files (no temporaries left).
  EXPECT_EQ(entries(dir), (std::vector<std::string>{"bottom.png", "top.png"}));
}

TEST(Image, PngIsOpaque) {
  const auto dir = test::temp_dir("image-opaque");
  std::vector<std::uint8_t> rgba = pattern(4, 2);
  for (std::size_t i = 3; i < rgba.size(); i += 4) rgba[i] = 10;  // nearly transparent input
  write_png(dir / "a.png", 4, 2, rgba, false);
  const Image image = load_image(dir / "a.png");
  ASSERT_EQ(image.rgba.size(), rgba.size());
  for (std::size_t i = 0; i < rgba.size(); ++i)
    EXPECT_EQ(image.rgba[i], i % 4 == 3 ? 255 : rgba[i]) << i;
}

TEST(Image, WritingReplacesAnExistingFile) {
  const auto dir = test::temp_dir("image-replace");
  write_png(dir / "a.png", 5, 3, pattern(5, 3), false);
  write_png(dir / "a.png", 2, 2, pattern(2, 2), false);
  const Image image = load_image(dir / "a.png");
  EXPECT_EQ(image.width, 2);
  EXPECT_EQ(image.rgba, pattern(2, 2));
  EXPECT_EQ(entries(dir), (std::vector<std::string>{"a.png"}));
}

TEST(Image, WritingIntoAMissingFolderThrowsAndLeavesNothing) {
  const auto dir = test::temp_dir("image-missing-folder");
  const fs::path path = dir / "nowhere" / "x.png";
  const std::string message = test::error_of([&] { write_png(path, 5, 3, pattern(5, 3), false); });
  EXPECT_NE(message.find(path.string()), std::string::npos) << message;
  EXPECT_FALSE(fs::exists(dir / "nowhere"));
  EXPECT_TRUE(entries(dir).empty());
}

TEST(Image, WritingOntoAFolderThrows) {
  const auto dir = test::temp_dir("image-onto-folder");
  fs::create_directory(dir / "taken.png");
  const std::string message = test::error_of([&] { write_png(dir / "taken.png", 5, 3, pattern(5, 3), false); });
  EXPECT_NE(message.find("taken.png"), std::string::npos) << message;
  EXPECT_EQ(entries(dir), (std::vector<std::string>{"taken.png"}));
}

TEST(Image, WrongPixelCountThrowsNamingTheFile) {
  const auto dir = test::temp_dir("image-bad-size");
  std::vector<std::uint8_t> rgba = pattern(5, 3);
  rgba.pop_back();
  const std::string message = test::error_of([&] { write_png(dir / "x.png", 5, 3, rgba, true); });
  EXPECT_NE(message.find("x.png"), std::string::npos) << message;
  EXPECT_THROW(write_png(dir / "y.png", 0, 3, {}, true), Error);
  EXPECT_TRUE(entries(dir).empty());
}

TEST(Image, LoadingAMissingFileThrowsNamingIt) {
  const auto dir = test::temp_dir("image-load-missing");
  const fs::path path = dir / "absent.png";
  const std::string message = test::error_of([&] { load_image(path); });
  EXPECT_NE(message.find(path.string()), std::string::npos) << message;
  // A folder is not an image either.
  EXPECT_NE(test::error_of([&] { load_image(dir); }).find(dir.string()), std::string::npos);
}

TEST(Image, LoadingANonImageThrowsNamingIt) {
  const auto dir = test::temp_dir("image-load-bad");
  const fs::path text = dir / "notes.png";
  std::ofstream(text) << "this is not a picture\n";
  std::string message = test::error_of([&] { load_image(text); });
  EXPECT_NE(message.find(text.string()), std::string::npos) << message;
  EXPECT_NE(message.find("not a PNG or JPEG"), std::string::npos) << message;

  // A PNG cut short does not decode either.
  write_png(dir / "whole.png", 64, 64, pattern(64, 64), false);
  const auto size = fs::file_size(dir / "whole.png");
  fs::copy_file(dir / "whole.png", dir / "cut.png");
  fs::resize_file(dir / "cut.png", size / 2);
  message = test::error_of([&] { load_image(dir / "cut.png"); });
  EXPECT_NE(message.find("cut.png"), std::string::npos) << message;

  const fs::path empty = dir / "empty.jpg";
  std::ofstream{empty};
  message = test::error_of([&] { load_image(empty); });
  EXPECT_NE(message.find("empty.jpg"), std::string::npos) << message;
}

}  // namespace
}  // namespace orate::render
