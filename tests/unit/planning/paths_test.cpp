#include <gtest/gtest.h>
#include <unistd.h>

#include <cmath>
#include <filesystem>
#include <fstream>

#include "roachlab/core/robot_constants.hpp"
#include "roachlab/planning/paths.hpp"

namespace rp = roachlab::planning;

namespace {
using roachlab::kPi;
}

TEST(PlanningPaths, PaperWaypointsInTheStartFrame) {
  const auto straight = rp::paper_waypoints(rp::PathKind::kStraight);
  ASSERT_EQ(straight.size(), 40u);
  EXPECT_DOUBLE_EQ(straight.front().x, 0.0);
  EXPECT_DOUBLE_EQ(straight.back().x, 39.0);
  for (const auto& p : straight)
    EXPECT_DOUBLE_EQ(p.y, 0.0);

  const auto left = rp::paper_waypoints(rp::PathKind::kLeft);
  ASSERT_EQ(left.size(), 10u);  // (0,0) (1,0) (1.8,0.2) (2,1) ... (2,7)
  EXPECT_DOUBLE_EQ(left[2].x, 1.8);
  EXPECT_DOUBLE_EQ(left[2].y, 0.2);
  EXPECT_DOUBLE_EQ(left[3].y, 1.0);
  EXPECT_DOUBLE_EQ(left.back().x, 2.0);
  EXPECT_DOUBLE_EQ(left.back().y, 7.0);

  const auto right = rp::paper_waypoints(rp::PathKind::kRight);
  ASSERT_EQ(right.size(), 5u);
  EXPECT_DOUBLE_EQ(right[2].y, -0.2);
  EXPECT_DOUBLE_EQ(right.back().y, -2.0);

  const auto zig = rp::paper_waypoints(rp::PathKind::kZigzag);
  ASSERT_EQ(zig.size(), 5u);
  const double ys[] = {0, 1, 0, 1, 0};
  for (int i = 0; i < 5; ++i) {
    EXPECT_DOUBLE_EQ(zig[static_cast<std::size_t>(i)].x, i);
    EXPECT_DOUBLE_EQ(zig[static_cast<std::size_t>(i)].y, ys[i]);
  }
  EXPECT_THROW(rp::paper_waypoints(rp::PathKind::kCustom), std::invalid_argument);
}

TEST(PlanningPaths, RelativeToRotatedTranslatedStartPose) {
  // Start at (1, 2) facing +y: "forward" is world +y, "left" is world -x.
  const rp::Pose2 start{1.0, 2.0, kPi / 2};
  const rp::Path p = rp::make_path(rp::PathKind::kRight, start);
  ASSERT_EQ(p.waypoints().size(), 5u);
  EXPECT_NEAR(p.waypoints()[0].x, 1.0, 1e-12);
  EXPECT_NEAR(p.waypoints()[0].y, 2.0, 1e-12);
  // local (1, 0) -> world (1, 3); local (1.8, -0.2) -> world (1.2, 3.8); (2, -2) -> (3, 4)
  EXPECT_NEAR(p.waypoints()[1].x, 1.0, 1e-12);
  EXPECT_NEAR(p.waypoints()[1].y, 3.0, 1e-12);
  EXPECT_NEAR(p.waypoints()[2].x, 1.2, 1e-12);
  EXPECT_NEAR(p.waypoints()[2].y, 3.8, 1e-12);
  EXPECT_NEAR(p.waypoints()[4].x, 3.0, 1e-12);
  EXPECT_NEAR(p.waypoints()[4].y, 4.0, 1e-12);
  EXPECT_NEAR(p.segment_heading(0), kPi / 2, 1e-12);
  EXPECT_NEAR(p.segment_heading(3), 0.0, 1e-12);  // local -y = world +x
  EXPECT_EQ(p.kind(), rp::PathKind::kRight);

  // Scale shrinks every local coordinate; start pose at 135 degrees.
  const rp::Pose2 s2{-0.5, 0.25, 3 * kPi / 4};
  const rp::Path z = rp::make_path(rp::PathKind::kZigzag, s2, 0.5);
  const double c = std::cos(s2.yaw), s = std::sin(s2.yaw);
  // local (1, 1) * 0.5
  EXPECT_NEAR(z.waypoints()[1].x, -0.5 + c * 0.5 - s * 0.5, 1e-12);
  EXPECT_NEAR(z.waypoints()[1].y, 0.25 + s * 0.5 + c * 0.5, 1e-12);
  EXPECT_NEAR(z.length(), 4 * 0.5 * std::sqrt(2.0), 1e-12);
  EXPECT_THROW(rp::make_path(rp::PathKind::kZigzag, s2, 0.0), std::invalid_argument);
  EXPECT_THROW(rp::make_path(rp::PathKind::kZigzag, s2, -1.0), std::invalid_argument);
}

TEST(PlanningPaths, DefaultWeightsPerPath) {
  EXPECT_EQ(rp::default_weights(rp::PathKind::kStraight), (rp::CostWeights{30, 10, 5}));
  EXPECT_EQ(rp::default_weights(rp::PathKind::kLeft), (rp::CostWeights{30, 10, 5}));
  EXPECT_EQ(rp::default_weights(rp::PathKind::kZigzag), (rp::CostWeights{60, 10, 5}));
  EXPECT_EQ(rp::default_weights(rp::PathKind::kRight), (rp::CostWeights{75, 5, 5}));
  EXPECT_EQ(rp::default_weights(rp::PathKind::kCustom), (rp::CostWeights{50, 10, 5}));
  EXPECT_EQ(rp::kPaperWeights, (rp::CostWeights{50, 10, 5}));
}

TEST(PlanningPaths, NamesRoundTrip) {
  for (auto k : {rp::PathKind::kStraight, rp::PathKind::kLeft, rp::PathKind::kRight,
                 rp::PathKind::kZigzag}) {
    auto back = rp::path_kind_from_name(rp::path_kind_name(k));
    ASSERT_TRUE(back.has_value());
    EXPECT_EQ(*back, k);
  }
  EXPECT_FALSE(rp::path_kind_from_name("circle").has_value());
  EXPECT_FALSE(rp::path_kind_from_name("custom").has_value());
}

TEST(PlanningPaths, RejectsDegeneratePaths) {
  EXPECT_THROW(rp::Path({{0, 0}}), std::invalid_argument);
  EXPECT_THROW(rp::Path({{0, 0}, {1, 0}, {1, 0}}), std::invalid_argument);
  EXPECT_THROW(rp::Path({{0, 0}, {NAN, 0}}), std::invalid_argument);
  const rp::Path ok({{0, 0}, {3, 4}});
  EXPECT_EQ(ok.segment_count(), 1);
  EXPECT_DOUBLE_EQ(ok.segment_length(0), 5.0);
  EXPECT_DOUBLE_EQ(ok.length(), 5.0);
}

TEST(PlanningPaths, ParsesTheTextFormat) {
  const auto pts = rp::parse_waypoints("# a square corner\n0 0\n\n  1.5 0   # east\n1.5\t2\r\n");
  ASSERT_EQ(pts.size(), 3u);
  EXPECT_DOUBLE_EQ(pts[1].x, 1.5);
  EXPECT_DOUBLE_EQ(pts[2].y, 2.0);

  try {
    rp::parse_waypoints("0 0\n1 0\n1 x\n", "corner.txt");
    FAIL() << "no error";
  } catch (const rp::PathFormatError& e) {
    EXPECT_EQ(e.line(), 3);
    EXPECT_EQ(e.source(), "corner.txt");
    EXPECT_NE(std::string(e.what()).find("corner.txt:3"), std::string::npos);
    EXPECT_NE(std::string(e.what()).find("1 x"), std::string::npos);
  }
  EXPECT_THROW(rp::parse_waypoints("0 0\n1 0 2\n"), rp::PathFormatError);  // three numbers
  EXPECT_THROW(rp::parse_waypoints("0 0\n"), rp::PathFormatError);         // one point
  EXPECT_THROW(rp::parse_waypoints("0 0\n0 0\n"), rp::PathFormatError);    // repeated
  try {
    rp::parse_waypoints("0 0\n1 1\n1 1\n");
    FAIL() << "no error";
  } catch (const rp::PathFormatError& e) {
    EXPECT_EQ(e.line(), 3);
  }
}

TEST(PlanningPaths, ReadsWaypointFiles) {
  const auto dir = std::filesystem::temp_directory_path();
  const auto file = dir / ("roachlab_planning_path_" + std::to_string(::getpid()) + ".txt");
  {
    std::ofstream out(file);
    out << "0 0\n0.5 0.5\n1 0\n";
  }
  const auto pts = rp::read_waypoints(file);
  std::filesystem::remove(file);
  ASSERT_EQ(pts.size(), 3u);
  const rp::Path p = rp::path_relative_to(pts, {0, 0, kPi}, 2.0);
  EXPECT_NEAR(p.waypoints()[2].x, -2.0, 1e-12);
  EXPECT_NEAR(p.waypoints()[2].y, 0.0, 1e-12);
  try {
    rp::read_waypoints(dir / "roachlab_no_such_path_file.txt");
    FAIL() << "no error";
  } catch (const rp::PathFormatError& e) {
    EXPECT_EQ(e.line(), 0);
    EXPECT_NE(std::string(e.what()).find("roachlab_no_such_path_file.txt"), std::string::npos);
  }
}

// A file given by mistake (a device that never ends, a directory, a huge log) is refused with
// its name, after reading at most the size limit, never read on.
TEST(PlanningPaths, RefusesFilesThatAreNotWaypointFiles) {
  auto expect_refused = [](const std::filesystem::path& f, const std::string& what) {
    try {
      rp::read_waypoints(f);
      FAIL() << f << ": no error";
    } catch (const rp::PathFormatError& e) {
      EXPECT_NE(std::string(e.what()).find(what), std::string::npos) << e.what();
    }
  };
  expect_refused("/dev/zero", "larger than");
  expect_refused(std::filesystem::temp_directory_path(), "directory");
  const auto file = std::filesystem::temp_directory_path() /
                    ("roachlab_planning_big_" + std::to_string(::getpid()) + ".txt");
  {
    std::ofstream out(file);
    for (std::size_t i = 0; i <= rp::kMaxWaypoints; ++i)
      out << i << " 0\n";
  }
  expect_refused(file, "more than 10000 waypoints");
  {
    std::ofstream out(file);
    out << "0 0\n1 0\n" << std::string(rp::kMaxWaypointFileBytes, '#') << "\n";
  }
  expect_refused(file, "larger than");
  std::filesystem::remove(file);
}
