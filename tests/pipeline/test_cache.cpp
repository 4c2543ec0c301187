// Pruning the cached defaults of other builds (default_motion_database.hpp, prune_cache).
#include <gtest/gtest.h>

#include <chrono>
#include <filesystem>
#include <fstream>
#include <set>
#include <string>

#include "orate/pipeline/default_motion_database.hpp"
#include "test_data.hpp"

namespace orate::pipeline {
namespace {

namespace fs = std::filesystem;

// A file written `age` minutes ago.
void write_aged(const fs::path& file, int age) {
  std::ofstream(file) << "cached";
  fs::last_write_time(file, fs::file_time_type::clock::now() - std::chrono::minutes(age));
}

std::set<std::string> names_in(const fs::path& dir) {
  std::set<std::string> names;
  for (const auto& entry : fs::directory_iterator(dir)) names.insert(entry.path().filename().string());
  return names;
}

TEST(PruneCache, KeepsTheNewestOfTheFamilyAndTheFileJustWritten) {
  const fs::path dir = orate::test::temp_dir("prune_cache");
  // The one just written is the oldest by its time here: it stays all the same.
  write_aged(dir / "gestures-a.omdb", 50);
  for (int k = 1; k <= 4; ++k) write_aged(dir / ("gestures-old" + std::to_string(k) + ".omdb"), 10 * k);
  write_aged(dir / "gestures-other.txt", 100);        // another extension
  write_aged(dir / "default-avatar-x.glb", 100);      // another family
  prune_cache(dir / "gestures-a.omdb", "gestures-", ".omdb");
  const std::set<std::string> expected = {"gestures-a.omdb", "gestures-old1.omdb", "gestures-old2.omdb",
                                          "gestures-other.txt", "default-avatar-x.glb"};
  EXPECT_EQ(names_in(dir), expected);
  EXPECT_EQ(kKeptCacheFiles, 3u);
}

TEST(PruneCache, AFewFilesAreLeftAlone) {
  const fs::path dir = orate::test::temp_dir("prune_cache_few");
  write_aged(dir / "default-avatar-1.glb", 5);
  write_aged(dir / "default-avatar-2.glb", 50);
  write_aged(dir / "default-avatar-3.glb", 500);
  prune_cache(dir / "default-avatar-1.glb", "default-avatar-", ".glb");
  EXPECT_EQ(names_in(dir).size(), 3u);
}

TEST(PruneCache, AMissingFolderIsNoError) {
  EXPECT_NO_THROW(prune_cache(orate::test::temp_dir("prune_cache_gone") / "no" / "x.glb",
                              "default-avatar-", ".glb"));
}

}  // namespace
}  // namespace orate::pipeline
