// The motion database on the shared mocap: the ZEGGS speech take (beat nodes) and the Bandai
// gestures with the project's annotations (semantic nodes). Skips without the data.
#include <gtest/gtest.h>

#include <set>

#include "orate/body/build.hpp"
#include "test_data.hpp"

namespace orate::body {
namespace {

constexpr double kFrameSeconds = 1.0 / 30.0;

TEST(MotionDbData, ZeggsAndBandaiGiveBeatAndSemanticNodesInOneGraph) {
  const auto mocap = orate::test::data_file("mocap");
  if (mocap.empty() || orate::test::data_file("mocap/zeggs/067_Speech_2_x_1_0.bvh").empty() ||
      orate::test::data_file("mocap/bandai/dataset-1").empty())
    GTEST_SKIP() << "shared mocap not available";
  BuildOptions options;
  options.annotations = ORATE_BANDAI_ANNOTATIONS;
  options.skeleton_source = "zeggs/067_Speech_2_x_1_0.bvh";
  const MotionDatabase db = build_motion_database(mocap, options);

  EXPECT_EQ(db.takes.size(), 82u);
  EXPECT_EQ(db.skeleton.size(), 75);
  std::set<text::SemanticKind> kinds;
  int beats = 0;
  for (int n = 0; n < static_cast<int>(db.nodes.size()); ++n) {
    const MotionNode& node = db.nodes[static_cast<std::size_t>(n)];
    const std::string& source = db.takes[static_cast<std::size_t>(node.take)].source;
    if (node.kind) {
      kinds.insert(*node.kind);
      EXPECT_EQ(source.rfind("bandai/", 0), 0u) << source;
    } else {
      ++beats;
      EXPECT_EQ(source, "zeggs/067_Speech_2_x_1_0.bvh");
      EXPECT_LE(db.node_seconds(n), options.segmentation.max_node_seconds + kFrameSeconds);
    }
  }
  // 69 s of speech in nodes of 0.5 to 2.5 s.
  EXPECT_GE(beats, 28);
  for (auto kind : {text::SemanticKind::thanks, text::SemanticKind::farewell,
                    text::SemanticKind::greeting, text::SemanticKind::here})
    EXPECT_TRUE(kinds.contains(kind)) << text::to_string(kind);
  EXPECT_LE(db.report.nodes_dropped, db.report.nodes_before_pruning / 10);
  EXPECT_GT(db.edges.size(), db.nodes.size());
}

TEST(MotionDbData, BandaiAloneUsesItsOwnSkeleton) {
  const auto bandai = orate::test::data_file("mocap/bandai/dataset-2");
  if (bandai.empty()) GTEST_SKIP() << "shared mocap not available";
  BuildOptions options;
  options.annotations = ORATE_BANDAI_ANNOTATIONS;
  const MotionDatabase db = build_motion_database(bandai, options);
  EXPECT_EQ(db.takes.size(), 18u);
  EXPECT_EQ(db.skeleton.size(), 22);
  for (const MotionNode& node : db.nodes) EXPECT_TRUE(node.kind.has_value());
  // Eighteen whole-take nodes: the largest component keeps a few, joining keeps all.
  EXPECT_EQ(db.report.nodes_before_pruning, 18);
  EXPECT_EQ(db.report.nodes_before_pruning - db.report.nodes_dropped, static_cast<int>(db.nodes.size()));
  options.graph.connect_components = true;
  const MotionDatabase joined = build_motion_database(bandai, options);
  EXPECT_EQ(joined.nodes.size(), 18u);
  EXPECT_EQ(joined.report.nodes_dropped, 0);
}

}  // namespace
}  // namespace orate::body
