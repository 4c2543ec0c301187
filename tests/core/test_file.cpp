#include <gtest/gtest.h>

#include <filesystem>

#include "orate/core/error.hpp"
#include "orate/core/file.hpp"
#include "test_data.hpp"

namespace orate {
namespace {

namespace fs = std::filesystem;

TEST(AtomicOutput, WritesOnlyOnCommit) {
  auto dir = test::temp_dir("atomic");
  auto target = dir / "out.txt";
  {
    AtomicOutput out(target);
    write_text_file(out.temp_path(), "partial");
    // not committed: the destructor removes the temporary and leaves no target
  }
  EXPECT_FALSE(fs::exists(target));
  EXPECT_TRUE(fs::is_empty(dir));
  write_text_file(target, "done");
  EXPECT_EQ(read_text_file(target, 100), "done");
}

TEST(AtomicOutput, RefusesMissingFolderAndDirectories) {
  auto dir = test::temp_dir("atomic-bad");
  EXPECT_THROW(AtomicOutput{dir / "missing" / "x.txt"}, Error);
  EXPECT_THROW(AtomicOutput{dir}, Error);
  EXPECT_THROW(AtomicOutput{""}, Error);
}

TEST(ReadTextFile, ErrorsNameTheFile) {
  auto dir = test::temp_dir("read");
  try {
    read_text_file(dir / "nope.txt", 100);
    FAIL();
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("nope.txt: file not found"), std::string::npos);
  }
  EXPECT_THROW(read_text_file(dir, 100), Error);
  write_text_file(dir / "big.txt", std::string(200, 'x'));
  EXPECT_THROW(read_text_file(dir / "big.txt", 100), Error);
}

}  // namespace
}  // namespace orate
