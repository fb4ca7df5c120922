#include <gtest/gtest.h>

#include <cmath>

#include "roachlab/core/robot_constants.hpp"
#include "roachlab/planning/cost.hpp"

namespace rp = roachlab::planning;

namespace {

using roachlab::kPi;
const rp::CostWeights kW{50.0, 10.0, 5.0};

// One candidate per entry of `ys`, walking x = 0.1, 0.2, ... with heading yaw.
rp::RolloutPoints walk(const std::vector<double>& ys, int horizon, double yaw = 0.0) {
  rp::RolloutPoints p;
  p.resize(static_cast<Eigen::Index>(ys.size()), horizon);
  for (std::size_t i = 0; i < ys.size(); ++i) {
    for (int h = 0; h < horizon; ++h) {
      const auto r = static_cast<Eigen::Index>(i);
      p.x(r, h) = static_cast<float>(0.1 * (h + 1));
      p.y(r, h) = static_cast<float>(ys[i]);
      p.cos_yaw(r, h) = static_cast<float>(std::cos(yaw));
      p.sin_yaw(r, h) = static_cast<float>(std::sin(yaw));
    }
  }
  return p;
}

void set_point(rp::RolloutPoints& p, Eigen::Index i, int h, double x, double y, double yaw) {
  p.x(i, h) = static_cast<float>(x);
  p.y(i, h) = static_cast<float>(y);
  p.cos_yaw(i, h) = static_cast<float>(std::cos(yaw));
  p.sin_yaw(i, h) = static_cast<float>(std::sin(yaw));
}

const rp::Path kLine({{0, 0}, {1, 0}, {2, 0}});
const rp::Path kCorner({{0, 0}, {1, 0}, {1, 1}});

}  // namespace

TEST(PlanningCost, OnThePathOnlyProgressCounts) {
  const auto pts = walk({0.0}, 4);
  rp::CandidateCosts c;
  rp::score_candidates(kLine, 0, kW, pts, c);
  // progress: (0 - .1) + (.1 - .2) + (.2 - .3) + (.3 - .4) = -0.4
  EXPECT_NEAR(c.distance[0], 0.0, 1e-6);
  EXPECT_NEAR(c.heading[0], 0.0, 1e-6);
  EXPECT_NEAR(c.progress[0], -0.4, 1e-6);
  EXPECT_NEAR(c.total[0], 10.0 * -0.4, 1e-5);
  EXPECT_EQ(c.segment[0], 0);
}

TEST(PlanningCost, OffsetByDAddsFpTimesDPerPoint) {
  const auto pts = walk({0.0, 0.2, -0.3}, 4);
  rp::CandidateCosts c;
  rp::score_candidates(kLine, 0, kW, pts, c);
  const double d[] = {0.0, 0.2, 0.3};
  for (int i = 0; i < 3; ++i) {
    EXPECT_NEAR(c.distance[i], 4 * d[i], 1e-6) << i;
    EXPECT_NEAR(c.progress[i], -0.4, 1e-6) << i;
    EXPECT_NEAR(c.total[i], kW.fp * 4 * d[i] + kW.ff * -0.4, 1e-5) << i;
  }
  // Weights are configurable and scale each term.
  rp::score_candidates(kLine, 0, {1.0, 0.0, 0.0}, pts, c);
  EXPECT_NEAR(c.total[1], 0.8, 1e-6);
}

TEST(PlanningCost, HeadingErrorWrapsToZeroPi) {
  EXPECT_NEAR(rp::heading_error(0.5, 0.0), 0.5, 1e-12);
  EXPECT_NEAR(rp::heading_error(-0.5, 0.0), 0.5, 1e-12);
  EXPECT_NEAR(rp::heading_error(3.0, -3.0), 2 * kPi - 6.0, 1e-12);
  EXPECT_NEAR(rp::heading_error(-3.1, 3.1), 2 * kPi - 6.2, 1e-12);
  EXPECT_NEAR(rp::heading_error(kPi, 0.0), kPi, 1e-12);
  EXPECT_NEAR(rp::heading_error(7.0, 0.5), std::abs(7.0 - 0.5 - 2 * kPi), 1e-12);

  // A path heading pi (towards -x) and a candidate at yaw -3.0: error pi - 3, not 3 + pi.
  const rp::Path back({{0, 0}, {-1, 0}, {-2, 0}});
  rp::RolloutPoints p;
  p.resize(1, 2);
  set_point(p, 0, 0, -0.1, 0.0, -3.0);
  set_point(p, 0, 1, -0.2, 0.0, 3.0);
  rp::CandidateCosts c;
  rp::score_candidates(back, 0, kW, p, c);
  EXPECT_NEAR(c.heading[0], 2 * (kPi - 3.0), 1e-6);
  EXPECT_NEAR(c.progress[0], -0.2, 1e-6);
}

TEST(PlanningCost, SwitchRuleStrictVersusNonStrict) {
  // (0.75, 0.25) is exactly 0.25 from both segments of the corner.
  EXPECT_DOUBLE_EQ(rp::project_onto_segment(kCorner, 0, 0.75, 0.25).distance, 0.25);
  EXPECT_DOUBLE_EQ(rp::project_onto_segment(kCorner, 1, 0.75, 0.25).distance, 0.25);
  EXPECT_TRUE(rp::switches_segment(kCorner, 0, 0.75, 0.25, rp::SwitchRule::kNonStrict));
  EXPECT_FALSE(rp::switches_segment(kCorner, 0, 0.75, 0.25, rp::SwitchRule::kStrict));
  EXPECT_TRUE(rp::switches_segment(kCorner, 0, 0.9, 0.3, rp::SwitchRule::kStrict));
  EXPECT_FALSE(rp::switches_segment(kCorner, 1, 5.0, 5.0, rp::SwitchRule::kNonStrict));  // last

  // A candidate at the equidistant point switches (non-strict) ...
  rp::RolloutPoints p;
  p.resize(1, 1);
  set_point(p, 0, 0, 0.75, 0.25, kPi / 2);
  rp::CandidateCosts c;
  rp::score_candidates(kCorner, 0, kW, p, c);
  EXPECT_EQ(c.segment[0], 1);
  EXPECT_NEAR(c.distance[0], 0.25, 1e-6);
  EXPECT_NEAR(c.progress[0], 0.0, 1e-12);  // switched: no progress term
  // heading is measured against the segment before the switch (direction 0), as the code does
  EXPECT_NEAR(c.heading[0], kPi / 2, 1e-6);
  EXPECT_NEAR(c.total[0], 50 * 0.25 + 5 * kPi / 2, 1e-5);

  // ... the robot's tracker (strict) does not.
  rp::PathTracker tracker(kCorner);
  tracker.update(0.75, 0.25);
  EXPECT_EQ(tracker.segment(), 0);
  EXPECT_FALSE(tracker.switched_last_update());
  tracker.update(0.9, 0.3);
  EXPECT_EQ(tracker.segment(), 1);
  EXPECT_TRUE(tracker.switched_last_update());
}

TEST(PlanningCost, OnceSwitchedACandidateStays) {
  rp::RolloutPoints p;
  p.resize(2, 3);
  // candidate 0: along segment 0, switches at the equidistant point, then comes back to
  // (0.5, 0): it is now measured against segment 1 (0.5 away), not segment 0 (0 away).
  set_point(p, 0, 0, 0.5, 0.0, 0.0);
  set_point(p, 0, 1, 0.75, 0.25, kPi / 2);
  set_point(p, 0, 2, 0.5, 0.0, kPi / 2);
  // candidate 1: never switches.
  set_point(p, 1, 0, 0.2, 0.0, 0.0);
  set_point(p, 1, 1, 0.4, 0.0, 0.0);
  set_point(p, 1, 2, 0.6, 0.1, 0.0);
  rp::CandidateCosts c;
  rp::score_candidates(kCorner, 0, kW, p, c);
  EXPECT_EQ(c.segment[0], 1);
  EXPECT_NEAR(c.distance[0], 0.0 + 0.25 + 0.5, 1e-6);
  EXPECT_NEAR(c.progress[0], -0.5, 1e-6);  // only the first point, before the switch
  EXPECT_NEAR(c.heading[0], kPi / 2 + 0.0, 1e-6);
  EXPECT_NEAR(c.total[0], 50 * 0.75 + 10 * -0.5 + 5 * kPi / 2, 1e-5);
  EXPECT_EQ(c.segment[1], 0);
  EXPECT_NEAR(c.distance[1], 0.1, 1e-6);
  EXPECT_NEAR(c.progress[1], -0.6, 1e-6);
  // Candidates starting on the robot's segment 1 are measured against it from the start.
  rp::score_candidates(kCorner, 1, kW, p, c);
  EXPECT_NEAR(c.distance[1], 0.8 + 0.6 + 0.4, 1e-6);
  EXPECT_THROW(rp::score_candidates(kCorner, 2, kW, p, c), std::out_of_range);
}

TEST(PlanningCost, ExecutedPathCost) {
  const std::vector<rp::Pose2> traj = {
      {0.0, 0.1, 0.1}, {0.5, 0.1, 0.1}, {1.0, 0.1, 0.1}, {1.5, 0.1, 0.1}};
  const auto s = rp::executed_path_cost(kLine, traj, kW);
  // points: (t 0, no switch), (t .5: -0.5), (equidistant: switch, no progress, t 0),
  // (segment 1 t .5: -0.5)
  EXPECT_EQ(s.points, 4);
  EXPECT_NEAR(s.distance, 0.4, 1e-12);
  EXPECT_NEAR(s.progress, -1.0, 1e-12);
  EXPECT_NEAR(s.heading, 0.4, 1e-12);
  EXPECT_NEAR(s.total, 50 * 0.4 - 10 * 1.0 + 5 * 0.4, 1e-9);
  EXPECT_NEAR(s.mean(), s.total / 4, 1e-12);
  EXPECT_EQ(s.final_segment, 1);
  EXPECT_EQ(rp::executed_path_cost(kLine, {}, kW).points, 0);
}

TEST(PlanningCost, TrackerFinishesAtTheGoalOrPastTheEnd) {
  const rp::Path fine({{0, 0}, {0.1, 0}, {0.2, 0}, {0.3, 0}});
  rp::PathTracker t(fine, 0.005);
  t.update(0.29, 0.0);  // at most one segment per update, as the paper's code
  EXPECT_EQ(t.segment(), 1);
  EXPECT_FALSE(t.finished());
  t.update(0.29, 0.0);
  t.update(0.29, 0.0);
  EXPECT_EQ(t.segment(), 2);
  EXPECT_FALSE(t.finished());  // 0.01 from the goal, t = 0.9 on the last segment
  t.update(0.297, 0.0);
  EXPECT_TRUE(t.finished());  // within 0.005 of (0.3, 0)
  t.reset();
  EXPECT_EQ(t.segment(), 0);
  EXPECT_FALSE(t.finished());

  rp::PathTracker p(rp::Path({{0, 0}, {1, 0}}), 0.01);
  p.update(0.9, 0.5);
  EXPECT_FALSE(p.finished());
  EXPECT_NEAR(p.t(), 0.9, 1e-12);
  EXPECT_NEAR(p.distance(), 0.5, 1e-12);
  p.update(1.2, 0.5);  // past the end of the last segment, far from the goal
  EXPECT_TRUE(p.finished());
}

TEST(PlanningCost, OffArena) {
  const rp::ArenaBounds a{-1.0, 2.0, -0.5, 0.5};
  EXPECT_FALSE(rp::off_arena(a, 0.0, 0.0));
  EXPECT_FALSE(rp::off_arena(a, 2.0, 0.5));
  EXPECT_TRUE(rp::off_arena(a, 2.01, 0.0));
  EXPECT_TRUE(rp::off_arena(a, 0.0, -0.6));
  EXPECT_TRUE(rp::off_arena(a, 1.95, 0.0, 0.1));
  EXPECT_TRUE(rp::off_arena(a, NAN, 0.0));
}

TEST(PlanningCost, HeadingLookaheadPullsTowardsTheLine) {
  // Candidates 0.2 m left of the line: parallel (yaw 0) and heading back at atan(0.2 / 0.4).
  const double back = -std::atan(0.2 / 0.4);
  rp::RolloutPoints pts;
  pts.resize(2, 1);
  set_point(pts, 0, 0, 0.5, 0.2, 0.0);
  set_point(pts, 1, 0, 0.5, 0.2, back);
  rp::CandidateCosts paper, pursuit;
  rp::score_candidates(kLine, 0, kW, pts, paper);
  rp::score_candidates(kLine, 0, kW, pts, pursuit, 0.4);
  // The paper's term: parallel is free, turning back costs its angle.
  EXPECT_NEAR(paper.heading[0], 0.0, 1e-6);
  EXPECT_NEAR(paper.heading[1], -back, 1e-6);
  // With the lookahead the reference points back at the line: the turned candidate is free and
  // the parallel one pays the angle; distance and progress are unchanged.
  EXPECT_NEAR(pursuit.heading[0], -back, 1e-6);
  EXPECT_NEAR(pursuit.heading[1], 0.0, 1e-6);
  EXPECT_LT(pursuit.total[1], pursuit.total[0]);
  EXPECT_NEAR(pursuit.distance[0], paper.distance[0], 1e-9);
  EXPECT_NEAR(pursuit.progress[1], paper.progress[1], 1e-9);
  // Right of the line it points left; on the line it is the paper's term.
  set_point(pts, 0, 0, 0.5, -0.2, -back);
  set_point(pts, 1, 0, 0.5, 0.0, 0.3);
  rp::score_candidates(kLine, 0, kW, pts, pursuit, 0.4);
  EXPECT_NEAR(pursuit.heading[0], 0.0, 1e-6);
  EXPECT_NEAR(pursuit.heading[1], 0.3, 1e-6);
  EXPECT_THROW(rp::score_candidates(kLine, 0, kW, pts, pursuit, -0.1), std::invalid_argument);
}

// A closed loop (last waypoint = first) is finished when the robot comes round, not at the
// start; a path whose end lies on an earlier segment is finished at the end, not when the robot
// first passes that point.
TEST(PlanningTracker, ClosedAndSelfCrossingPathsFinishAtTheirEnd) {
  const rp::Path loop({{0, 0}, {1, 0}, {1, 1}, {0, 1}, {0, 0}});
  rp::PathTracker t(loop, 0.1);
  t.update(0.0, 0.0);
  EXPECT_FALSE(t.finished()) << "a loop is not done at its start";
  // Walk round in 2 cm steps.
  auto walk = [&](double x0, double y0, double x1, double y1) {
    for (int i = 1; i <= 50; ++i) {
      t.update(x0 + (x1 - x0) * i / 50.0, y0 + (y1 - y0) * i / 50.0);
      if (t.finished())
        return;
    }
  };
  walk(0, 0, 1, 0);
  walk(1, 0, 1, 1);
  walk(1, 1, 0, 1);
  EXPECT_FALSE(t.finished());
  walk(0, 1, 0, 0);
  EXPECT_TRUE(t.finished());
  EXPECT_EQ(t.segment(), 3);

  // The end (0.5, 0) lies on the first segment.
  const rp::Path crossing({{0, 0}, {1, 0}, {1, 1}, {0.5, 1}, {0.5, 0}});
  rp::PathTracker c(crossing, 0.1);
  for (int i = 0; i <= 50; ++i) {
    c.update(i / 50.0, 0.0);
    EXPECT_FALSE(c.finished()) << "at x = " << i / 50.0;
  }
  for (int i = 1; i <= 50; ++i)
    c.update(1.0, i / 50.0);
  for (int i = 1; i <= 25; ++i)
    c.update(1.0 - i / 50.0, 1.0);
  for (int i = 1; i <= 50 && !c.finished(); ++i)
    c.update(0.5, 1.0 - i / 50.0);
  EXPECT_TRUE(c.finished());
  EXPECT_EQ(c.segment(), 3);
}
