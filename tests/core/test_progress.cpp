// Progress reporting: lines at 10% steps and a final total, a bar, silence, and durations.
#include <gtest/gtest.h>

#include <algorithm>
#include <cstdio>
#include <memory>
#include <string>
#include <vector>

#include "orate/core/progress.hpp"

namespace orate {
namespace {

// A temporary FILE* (not a terminal) and what was written to it.
struct Capture {
  std::unique_ptr<std::FILE, int (*)(std::FILE*)> file{std::tmpfile(), &std::fclose};
  std::string text() const {
    std::fflush(file.get());
    std::rewind(file.get());
    std::string out;
    char buffer[4096];
    std::size_t n;
    while ((n = std::fread(buffer, 1, sizeof buffer, file.get())) > 0) out.append(buffer, n);
    return out;
  }
  std::vector<std::string> lines() const {
    std::vector<std::string> out;
    const std::string all = text();
    std::size_t start = 0;
    for (std::size_t end; (end = all.find('\n', start)) != std::string::npos; start = end + 1)
      out.push_back(all.substr(start, end - start));
    if (start < all.size()) out.push_back(all.substr(start) + "<no newline>");
    return out;
  }
};

bool contains(const std::string& text, const std::string& part) { return text.find(part) != std::string::npos; }

TEST(Progress, LinesAtTenPercentStepsAndAFinalTotal) {
  Capture capture;
  ASSERT_NE(capture.file, nullptr);
  {
    Progress progress("render", 200, "frames", Progress::Mode::lines, capture.file.get());
    for (long f = 1; f <= 200; ++f) progress.update(f);
    progress.finish();
  }
  const auto lines = capture.lines();
  ASSERT_EQ(lines.size(), 10u) << capture.text();
  for (int i = 0; i < 9; ++i) {
    const std::string& line = lines[static_cast<std::size_t>(i)];
    const int percent = 10 * (i + 1);
    EXPECT_EQ(line.rfind("render: ", 0), 0u) << line;
    EXPECT_TRUE(contains(line, std::to_string(percent) + "%")) << line;
    EXPECT_TRUE(contains(line, std::to_string(2 * percent) + "/200 frames")) << line;
    EXPECT_TRUE(contains(line, "ETA")) << line;
    EXPECT_FALSE(contains(line, "\r")) << line;
  }
  const std::string& last = lines.back();
  EXPECT_EQ(last.rfind("render: ", 0), 0u) << last;
  EXPECT_TRUE(contains(last, "100%")) << last;
  EXPECT_TRUE(contains(last, "200 frames in ")) << last;
  EXPECT_TRUE(contains(last, "frames/s")) << last;
}

TEST(Progress, LinesSkipNothingWhenUpdatesJump) {
  Capture capture;
  Progress progress("encode", 10, "steps", Progress::Mode::lines, capture.file.get());
  progress.update(3);   // 30%
  progress.update(3);   // the same step: no new line
  progress.update(8);   // 80%
  progress.update(99);  // clamped to the total: finish() prints it
  progress.finish();
  progress.finish();    // once only
  progress.update(5);   // after the end: nothing
  const auto lines = capture.lines();
  ASSERT_EQ(lines.size(), 3u) << capture.text();
  EXPECT_TRUE(contains(lines[0], " 30% 3/10 steps")) << lines[0];
  EXPECT_TRUE(contains(lines[1], " 80% 8/10 steps")) << lines[1];
  EXPECT_TRUE(contains(lines[2], "100% 10 steps in ")) << lines[2];
}

TEST(Progress, AutomaticIsLinesWhenNotATerminal) {
  Capture capture;
  {
    Progress progress("job", 4, "items", Progress::Mode::automatic, capture.file.get());
    for (long i = 1; i <= 4; ++i) progress.update(i);
    progress.finish();
  }
  const std::string text = capture.text();
  EXPECT_FALSE(contains(text, "\r")) << text;
  EXPECT_FALSE(contains(text, "\033")) << text;
  EXPECT_TRUE(contains(text, "job: 100% 4 items in ")) << text;
}

TEST(Progress, OffWritesNothing) {
  Capture capture;
  {
    Progress progress("render", 50, "frames", Progress::Mode::off, capture.file.get());
    for (long f = 1; f <= 50; ++f) progress.update(f);
    progress.finish();
  }
  {
    Progress unfinished("render", 50, "frames", Progress::Mode::off, capture.file.get());
    unfinished.update(20);
  }
  EXPECT_EQ(capture.text(), "");
}

TEST(Progress, UnfinishedLinesStopWithoutAFinalLine) {
  Capture capture;
  {
    Progress progress("render", 10, "frames", Progress::Mode::lines, capture.file.get());
    for (long f = 1; f <= 5; ++f) progress.update(f);
  }  // a failed job: no total line
  const auto lines = capture.lines();
  ASSERT_EQ(lines.size(), 5u) << capture.text();  // 10% .. 50%
  EXPECT_TRUE(contains(lines.back(), " 50% 5/10 frames")) << lines.back();
  EXPECT_FALSE(contains(capture.text(), " in ")) << capture.text();
}

TEST(Progress, BarRedrawsInPlaceAndEndsItsLine) {
  Capture capture;
  {
    Progress progress("render", 100, "frames", Progress::Mode::bar, capture.file.get());
    for (long f = 1; f <= 100; ++f) progress.update(f);
    progress.finish();
  }
  const std::string text = capture.text();
  ASSERT_FALSE(text.empty());
  EXPECT_EQ(text.front(), '\r');
  EXPECT_EQ(text.back(), '\n');
  EXPECT_EQ(std::count(text.begin(), text.end(), '\n'), 1) << text;  // one line, redrawn
  EXPECT_TRUE(contains(text, "[############################] 100%")) << text;
  EXPECT_TRUE(contains(text, "100 frames in ")) << text;

  // A bar left unfinished (an error) still ends its line, so the error starts on a new one.
  Capture failed;
  {
    Progress progress("render", 100, "frames", Progress::Mode::bar, failed.file.get());
    progress.update(30);
  }
  const std::string partial = failed.text();
  ASSERT_FALSE(partial.empty());
  EXPECT_EQ(partial.back(), '\n');
  EXPECT_TRUE(contains(partial, " 30% ")) << partial;
}

TEST(Progress, NothingToDoReportsZero) {
  Capture capture;
  Progress progress("render", 0, "frames", Progress::Mode::lines, capture.file.get());
  progress.finish();
  const auto lines = capture.lines();
  ASSERT_EQ(lines.size(), 1u) << capture.text();
  EXPECT_TRUE(contains(lines[0], " 0 frames in ")) << lines[0];
}

TEST(FormatDuration, MinutesAndHours) {
  EXPECT_EQ(format_duration(65), "1:05");
  EXPECT_EQ(format_duration(3725), "1:02:05");
  EXPECT_EQ(format_duration(0), "0:00");
  EXPECT_EQ(format_duration(9.4), "0:09");
  EXPECT_EQ(format_duration(59.6), "1:00");
  EXPECT_EQ(format_duration(3599), "59:59");
  EXPECT_EQ(format_duration(3600), "1:00:00");
  EXPECT_EQ(format_duration(36000 + 61), "10:01:01");
  EXPECT_EQ(format_duration(-5), "0:00");
}

}  // namespace
}  // namespace orate
