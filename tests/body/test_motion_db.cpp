#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <cstring>
#include <fstream>
#include <queue>

#include "body_test_support.hpp"
#include "orate/body/build.hpp"
#include "orate/body/motion_database.hpp"
#include "orate/core/error.hpp"
#include "test_data.hpp"

namespace orate::body {
namespace {

namespace fs = std::filesystem;
using ::testing::HasSubstr;

constexpr float kStoredFloatTolerance = 0.0f;  // float32 values round-trip exactly
constexpr double kFrameSeconds = 1.0 / 30.0;

std::string read_bytes(const fs::path& path) {
  std::ifstream in(path, std::ios::binary);
  return {std::istreambuf_iterator<char>(in), {}};
}
void write_bytes(const fs::path& path, const std::string& bytes) {
  std::ofstream(path, std::ios::binary).write(bytes.data(), static_cast<std::streamsize>(bytes.size()));
}

// Nodes reachable from `from` following edges (or reversed edges).
std::vector<bool> reachable(const MotionDatabase& db, int from, bool reversed) {
  std::vector<bool> seen(db.nodes.size(), false);
  std::queue<int> todo;
  todo.push(from);
  seen[static_cast<std::size_t>(from)] = true;
  while (!todo.empty()) {
    const int n = todo.front();
    todo.pop();
    for (const MotionEdge& e : db.edges) {
      const int a = reversed ? e.to : e.from, b = reversed ? e.from : e.to;
      if (a == n && !seen[static_cast<std::size_t>(b)]) {
        seen[static_cast<std::size_t>(b)] = true;
        todo.push(b);
      }
    }
  }
  return seen;
}

class TinyDatabase : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    dir_ = new fs::path(orate::test::temp_dir("body_tiny_db"));
    db_ = new MotionDatabase(test::build_tiny_database(*dir_));
  }
  static void TearDownTestSuite() {
    delete db_;
    delete dir_;
  }
  static fs::path* dir_;
  static MotionDatabase* db_;
};
fs::path* TinyDatabase::dir_ = nullptr;
MotionDatabase* TinyDatabase::db_ = nullptr;

TEST_F(TinyDatabase, HasTakesNodesAndTheAnnotatedSegment) {
  const MotionDatabase& db = *db_;
  ASSERT_EQ(db.takes.size(), 3u);
  EXPECT_EQ(db.takes[0].source, "sub/take_c.bvh");  // sorted by relative path
  EXPECT_EQ(db.takes[0].style, (std::vector<std::string>{"calm"}));
  EXPECT_EQ(db.frames.size(), static_cast<std::size_t>((4 + 6 + 5) * 30));
  int thanks = 0;
  for (int n = 0; n < static_cast<int>(db.nodes.size()); ++n) {
    const MotionNode& node = db.nodes[static_cast<std::size_t>(n)];
    if (node.kind) {
      ++thanks;
      EXPECT_EQ(*node.kind, text::SemanticKind::thanks);
      EXPECT_EQ(node.take, 0);
      EXPECT_EQ(node.first_frame, 30);  // 1.0 s .. 2.5 s kept whole
      EXPECT_EQ(node.end_frame, 75);
    } else {
      EXPECT_GE(db.node_seconds(n), db.report.min_node_seconds - kFrameSeconds);
      EXPECT_LE(db.node_seconds(n), db.report.max_node_seconds + kFrameSeconds);
    }
    EXPECT_GE(node.peak_strength, node.mean_strength);
    EXPECT_LT(node.stroke_frame, node.frame_count());
  }
  EXPECT_EQ(thanks, 1);
  EXPECT_GT(db.nodes.size(), 6u);
}

TEST_F(TinyDatabase, GesturingTakesAreLivelyStillOnesAreNot) {
  EXPECT_TRUE(lively(*db_));
  EXPECT_THAT(describe_motion_database(*db_, "tiny"), ::testing::HasSubstr("motion strength per node: median"));
  // Takes that barely sway: nearly still, said by motion-db info.
  const fs::path still = orate::test::temp_dir("body_still_db");
  for (int k = 0; k < 2; ++k) {
    motion::Clip clip = test::make_gesture_clip(4.0, 1.0, k);
    const motion::Pose rest = clip.frames.front();
    for (motion::Pose& pose : clip.frames) pose = rest;
    for (std::size_t f = 0; f < clip.frames.size(); ++f)
      clip.frames[f].translations[0].x() += 0.002 * std::sin(0.5 * static_cast<double>(f) / clip.frame_rate);
    motion::write_bvh(still / ("still_" + std::to_string(k) + ".bvh"), clip);
  }
  const MotionDatabase calm = build_motion_database(still);
  EXPECT_FALSE(lively(calm));
  EXPECT_THAT(describe_motion_database(calm, "still"), ::testing::HasSubstr("nearly still"));
}

TEST_F(TinyDatabase, BeatNodesStartNearStrengthMinima) {
  const MotionDatabase& db = *db_;
  for (const MotionNode& node : db.nodes) {
    if (node.kind || node.first_frame == 0) continue;
    const MotionTake& take = db.takes[static_cast<std::size_t>(node.take)];
    const float here = db.strength[static_cast<std::size_t>(take.first_frame + node.first_frame)];
    // A cut sits in a valley: no deeper than the node's own mean strength.
    EXPECT_LE(here, node.mean_strength) << take.source << " frame " << node.first_frame;
  }
}

TEST_F(TinyDatabase, GraphIsStronglyConnectedWithConsecutiveEdges) {
  const MotionDatabase& db = *db_;
  ASSERT_FALSE(db.edges.empty());
  EXPECT_GT(db.report.sigma, 0.0);
  const auto forward = reachable(db, 0, false), backward = reachable(db, 0, true);
  for (std::size_t n = 0; n < db.nodes.size(); ++n) {
    EXPECT_TRUE(forward[n]) << "node " << n << " unreachable";
    EXPECT_TRUE(backward[n]) << "node " << n << " cannot reach node 0";
  }
  for (int n = 0; n < static_cast<int>(db.nodes.size()); ++n)
    for (const MotionEdge& e : db.out_edges(n)) {
      EXPECT_EQ(e.from, n);
      EXPECT_NE(e.to, n);
      const MotionNode& a = db.nodes[static_cast<std::size_t>(e.from)];
      const MotionNode& b = db.nodes[static_cast<std::size_t>(e.to)];
      if (a.take == b.take && a.end_frame == b.first_frame) {
        EXPECT_EQ(e.cost, 0.0f);
      }
    }
  EXPECT_EQ(db.report.nodes_before_pruning - db.report.nodes_dropped, static_cast<int>(db.nodes.size()));
}

TEST_F(TinyDatabase, ExplicitSigmaControlsTheEdges) {
  BuildOptions options;
  options.graph.sigma = 1e-6;
  options.graph.min_edges_per_node = 0;
  const MotionDatabase sparse = build_motion_database(*dir_ / "takes", options);
  // Only the takes' own continuations remain: no cycle, so the largest component is one node.
  EXPECT_EQ(sparse.nodes.size(), 1u);
  EXPECT_EQ(sparse.report.nodes_dropped + 1, sparse.report.nodes_before_pruning);
  EXPECT_GT(sparse.report.seconds_dropped, 0.0);
  options.graph.sigma = 1e9;
  const MotionDatabase dense = build_motion_database(*dir_ / "takes", options);
  EXPECT_EQ(dense.edges.size(), dense.nodes.size() * (dense.nodes.size() - 1));
}

TEST_F(TinyDatabase, SaveLoadRoundTrip) {
  const fs::path file = *dir_ / "tiny.omdb";
  save_motion_database(file, *db_);
  const MotionDatabase back = load_motion_database(file);
  ASSERT_EQ(back.nodes.size(), db_->nodes.size());
  ASSERT_EQ(back.edges.size(), db_->edges.size());
  ASSERT_EQ(back.frames.size(), db_->frames.size());
  EXPECT_EQ(back.skeleton.size(), db_->skeleton.size());
  EXPECT_EQ(back.bones.find(motion::Bone::left_hand), db_->bones.find(motion::Bone::left_hand));
  for (std::size_t n = 0; n < back.nodes.size(); ++n) {
    EXPECT_EQ(back.nodes[n].kind, db_->nodes[n].kind);
    EXPECT_EQ(back.nodes[n].first_frame, db_->nodes[n].first_frame);
    EXPECT_EQ(back.nodes[n].stroke_frame, db_->nodes[n].stroke_frame);
  }
  for (std::size_t e = 0; e < back.edges.size(); ++e) {
    EXPECT_EQ(back.edges[e].to, db_->edges[e].to);
    EXPECT_NEAR(back.edges[e].cost, db_->edges[e].cost, kStoredFloatTolerance);
  }
  constexpr double kFloatRotationTolerance = 1e-6;  // float32 quaternion components
  const auto& a = back.frames[100].rotations;
  const auto& b = db_->frames[100].rotations;
  for (std::size_t j = 0; j < a.size(); ++j)
    EXPECT_NEAR(a[j].angularDistance(b[j]), 0.0, kFloatRotationTolerance * 10);
  EXPECT_EQ(back.takes[0].source, db_->takes[0].source);
  EXPECT_EQ(node_clip(back, 0).frame_count(), back.nodes[0].frame_count());
  EXPECT_EQ(describe_motion_database(back, "tiny"), describe_motion_database(*db_, "tiny"));
}

TEST_F(TinyDatabase, LoaderRefusesOtherVersionsTruncationAndForeignFiles) {
  const fs::path good = *dir_ / "good.omdb";
  save_motion_database(good, *db_);
  const std::string bytes = read_bytes(good);

  std::string other = bytes;
  const std::uint32_t version = 2;
  std::memcpy(other.data() + 8, &version, sizeof(version));
  write_bytes(*dir_ / "v2.omdb", other);
  EXPECT_EQ(test::error_of([&] { load_motion_database(*dir_ / "v2.omdb"); }),
            (*dir_ / "v2.omdb").string() +
                ": motion database format version 2, this orate reads version 1: rebuild it with "
                "'orate motion-db build'");

  for (std::size_t keep : {std::size_t{4}, std::size_t{20}, bytes.size() / 2, bytes.size() - 1}) {
    write_bytes(*dir_ / "cut.omdb", bytes.substr(0, keep));
    const std::string message = test::error_of([&] { load_motion_database(*dir_ / "cut.omdb"); });
    EXPECT_THAT(message, HasSubstr((*dir_ / "cut.omdb").string() + ": ")) << keep;
    EXPECT_TRUE(message.find("truncated") != std::string::npos ||
                message.find("not an orate motion database") != std::string::npos)
        << keep << ": " << message;
  }

  write_bytes(*dir_ / "text.omdb", "HIERARCHY\nROOT Hips\n");
  EXPECT_THAT(test::error_of([&] { load_motion_database(*dir_ / "text.omdb"); }),
              HasSubstr("not an orate motion database"));
  EXPECT_THAT(test::error_of([&] { load_motion_database(*dir_ / "absent.omdb"); }),
              HasSubstr("absent.omdb"));
  write_bytes(*dir_ / "tail.omdb", bytes + "x");
  EXPECT_THAT(test::error_of([&] { load_motion_database(*dir_ / "tail.omdb"); }),
              HasSubstr("1 unexpected bytes after the last section"));
}

TEST(MotionDbBuild, BadInputsNameTheFileAndProblem) {
  const fs::path root = orate::test::temp_dir("body_bad_inputs");
  auto make = [&](const std::string& name) {
    fs::create_directories(root / name);
    motion::write_bvh(root / name / "ok.bvh", test::make_gesture_clip(3.0, 1.0));
    return root / name;
  };
  fs::create_directories(root / "empty");
  test::write_text(root / "empty" / "notes.txt", "no motion here");
  EXPECT_EQ(test::error_of([&] { build_motion_database(root / "empty"); }),
            (root / "empty").string() + ": no .bvh files in the directory (searched recursively)");
  EXPECT_EQ(test::error_of([&] { build_motion_database(root / "missing"); }),
            (root / "missing").string() + ": no such directory");

  const fs::path unknown = make("unknown_kind");
  test::write_text(unknown / "ok.json",
                   R"({"format": "orate-motion-annotation", "version": 1, "segments": [{"kind": "dance"}]})");
  EXPECT_THAT(test::error_of([&] { build_motion_database(unknown); }),
              HasSubstr((unknown / "ok.json").string() + ": segment 0: unknown kind 'dance'"));

  const fs::path outside = make("outside");
  test::write_text(outside / "ok.json",
                   R"({"format": "orate-motion-annotation", "version": 1,
                       "segments": [{"kind": "yes", "start": 1.0, "end": 7.5}]})");
  EXPECT_THAT(test::error_of([&] { build_motion_database(outside); }),
              HasSubstr((outside / "ok.json").string() +
                        ": segment 0 (yes) ends at 7.500 s, after the take's end (3.000 s)"));

  const fs::path malformed = make("malformed");
  const std::string good = motion::format_bvh(test::make_gesture_clip(1.0, 1.0));
  test::write_text(malformed / "z_truncated.bvh", good.substr(0, good.size() * 3 / 4));
  EXPECT_THAT(test::error_of([&] { build_motion_database(malformed); }),
              HasSubstr((malformed / "z_truncated.bvh").string() + ":"));

  const fs::path nan_dir = make("nan");
  std::string with_nan = good;
  with_nan.replace(with_nan.rfind('\n', with_nan.size() - 2) + 1, 1, "nan ");
  test::write_text(nan_dir / "nan.bvh", with_nan);
  EXPECT_THAT(test::error_of([&] { build_motion_database(nan_dir); }),
              HasSubstr((nan_dir / "nan.bvh").string() + ":"));

  const fs::path file_not_dir = root / "empty" / "notes.txt";
  EXPECT_THAT(test::error_of([&] { build_motion_database(file_not_dir); }), HasSubstr("not a directory"));

  BuildOptions chosen;
  chosen.skeleton_source = "nobody.bvh";
  const fs::path plain = make("plain");
  EXPECT_THAT(test::error_of([&] { build_motion_database(plain, chosen); }),
              HasSubstr("no file 'nobody.bvh' to take the database skeleton from"));
}

}  // namespace
}  // namespace orate::body
