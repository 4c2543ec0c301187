#include <gtest/gtest.h>

#include <string>

#include "orate/core/timeline.hpp"

namespace orate {
namespace {

TEST(Timeline, FindAtReturnsTheCoveringItem) {
  Timeline<std::string> t{{"a", 0.0, 0.5}, {"b", 0.5, 1.0}, {"c", 1.5, 2.0}};
  EXPECT_EQ(find_at(t, 0.0), 0);
  EXPECT_EQ(find_at(t, 0.5), 1);
  EXPECT_EQ(find_at(t, 1.2), -1);  // gap
  EXPECT_EQ(find_at(t, 1.9), 2);
  EXPECT_EQ(find_at(t, 2.0), -1);  // end is exclusive
  EXPECT_EQ(find_at(t, -1.0), -1);
  EXPECT_DOUBLE_EQ(t[2].duration(), 0.5);
}

}  // namespace
}  // namespace orate
