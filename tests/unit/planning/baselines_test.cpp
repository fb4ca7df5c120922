#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>

#include "roachlab/core/robot_constants.hpp"
#include "roachlab/planning/baselines.hpp"
#include "unicycle_model.hpp"

namespace rp = roachlab::planning;
namespace rs = roachlab::state;
using planning_test::pose_state;

namespace {

using roachlab::kPi;

rp::ControlInput input(const rp::Task* task, const rs::State& s) {
  rp::ControlInput in;
  in.state = s;
  in.task = task;
  return in;
}

}  // namespace

TEST(PlanningDifferentialDrive, TurnsTowardThePath) {
  const rp::Task task = rp::make_task(rp::PathKind::kStraight);
  rp::DifferentialDrive dd;
  const double v = dd.settings().nominal;
  // On the path and aligned: both sides at the nominal rate.
  auto out = dd.act(input(&task, pose_state(0.5, 0.0, 0.0)));
  EXPECT_DOUBLE_EQ(out.action[0], v);
  EXPECT_DOUBLE_EQ(out.action[1], v);
  EXPECT_TRUE(out.sequence.empty());
  // Left of the path: turn right (left legs faster).
  out = dd.act(input(&task, pose_state(0.5, 0.1, 0.0)));
  EXPECT_GT(out.action[0], v);
  EXPECT_LT(out.action[1], v);
  EXPECT_NEAR(out.action[0] - v, dd.settings().k_lateral * 0.1, 1e-9);
  // Right of the path: turn left.
  out = dd.act(input(&task, pose_state(0.5, -0.1, 0.0)));
  EXPECT_LT(out.action[0], out.action[1]);
  // On the path but heading left of it: turn right.
  out = dd.act(input(&task, pose_state(0.5, 0.0, 0.2)));
  EXPECT_GT(out.action[0], out.action[1]);
  // Far off: the turn saturates at max_turn and the setpoints stay within bounds.
  out = dd.act(input(&task, pose_state(0.5, 5.0, 0.0)));
  EXPECT_DOUBLE_EQ(out.action[0], std::min(9.0, v + dd.settings().max_turn));
  EXPECT_DOUBLE_EQ(out.action[1], std::max(2.0, v - dd.settings().max_turn));
  rp::DifferentialDriveSettings fast;
  fast.nominal = 6.0;
  rp::DifferentialDrive dd6(fast);
  out = dd6.act(input(&task, pose_state(0.5, 5.0, 0.0)));
  EXPECT_DOUBLE_EQ(out.action[0], 9.0);  // 6 + 3.5 clamped to the 9 rev/s bound
  EXPECT_DOUBLE_EQ(out.action[1], 6.0 - fast.max_turn);
  rp::DifferentialDriveSettings tight;
  tight.left = {2.0, 7.0};
  tight.right = {2.0, 7.0};
  tight.nominal = 6.0;
  rp::DifferentialDrive dd2(tight);
  out = dd2.act(input(&task, pose_state(0.5, 5.0, 0.0)));
  EXPECT_DOUBLE_EQ(out.action[0], 7.0);
  EXPECT_DOUBLE_EQ(out.action[1], 6.0 - tight.max_turn);
  EXPECT_THROW(dd.act(input(nullptr, pose_state(0, 0, 0))), std::invalid_argument);
}

TEST(PlanningDifferentialDrive, UsesTheTrackedSegmentInAnyFrame) {
  // Right path from a start facing world +y; the robot on segment 3 (local (1.8,-0.2)->(2,-1)).
  const rp::Task task = rp::make_task(rp::PathKind::kRight, {0.0, 0.0, kPi / 2});
  const rp::Path& p = task.path;
  const double h = p.segment_heading(3);
  const rp::Point2 mid{0.5 * (p.segment_start(3).x + p.segment_end(3).x),
                       0.5 * (p.segment_start(3).y + p.segment_end(3).y)};
  EXPECT_NEAR(rp::signed_lateral_offset(p, 3, mid.x - 0.1 * std::sin(h), mid.y + 0.1 * std::cos(h)),
              0.1, 1e-12);
  rp::DifferentialDrive dd;
  auto in = input(&task, pose_state(mid.x - 0.1 * std::sin(h), mid.y + 0.1 * std::cos(h), h));
  in.segment = 3;
  const auto out = dd.act(in);
  EXPECT_GT(out.action[0], out.action[1]);  // left of that segment: turn right
}

TEST(PlanningDifferentialDrive, ClosedLoopOnAUnicycleConverges) {
  planning_test::UnicycleModel plant;
  const rp::Task task = rp::make_task(rp::PathKind::kStraight);
  rp::DifferentialDrive dd;
  rs::State s = pose_state(0.0, 0.3, 0.0);
  for (int k = 0; k < 80; ++k)
    s = plant.step(s, dd.act(input(&task, s)).action);
  EXPECT_LT(std::abs(s[rs::kY]), 0.03);
  EXPECT_GT(s[rs::kX], 1.0);
}

TEST(PlanningExplore, UniformInsideTheCircle) {
  rp::ExploreSettings es;
  es.seed = 5;
  rp::Explore ex(es);
  double lmin = 1e9, lmax = -1e9, rmin = 1e9, rmax = -1e9, lsum = 0;
  const int n = 2000;
  for (int k = 0; k < n; ++k) {
    const auto out = ex.act(input(nullptr, pose_state(0.3, -0.2, 1.0)));
    EXPECT_FALSE(ex.steering_back());
    lmin = std::min(lmin, out.action[0]);
    lmax = std::max(lmax, out.action[0]);
    rmin = std::min(rmin, out.action[1]);
    rmax = std::max(rmax, out.action[1]);
    lsum += out.action[0];
  }
  EXPECT_GE(lmin, 2.0);
  EXPECT_LE(lmax, 9.0);
  EXPECT_GE(rmin, 2.0);
  EXPECT_LE(rmax, 9.0);
  EXPECT_LT(lmin, 2.1);  // covers the range
  EXPECT_GT(rmax, 8.9);
  EXPECT_NEAR(lsum / n, 5.5, 0.2);  // uniform mean
  // Seeded: reset() repeats the draws.
  ex.reset();
  const auto a = ex.act(input(nullptr, pose_state(0, 0, 0)));
  rp::Explore ex2(es);
  EXPECT_EQ(a.action, ex2.act(input(nullptr, pose_state(0, 0, 0))).action);
}

TEST(PlanningExplore, SteersBackOutsideTheCircle) {
  rp::ExploreSettings es;
  es.centre_x = 1.0;
  es.centre_y = 1.0;
  rp::Explore ex(es);
  const double rs_ = es.range_small;
  for (int k = 0; k < 200; ++k) {
    // At (2, 1) facing +y: the centre (1, 1) is on the left -> turn left.
    auto out = ex.act(input(nullptr, pose_state(2.0, 1.0, kPi / 2)));
    EXPECT_TRUE(ex.steering_back());
    EXPECT_EQ(ex.turn_direction(), 1);
    EXPECT_GE(out.action[0], 2.0);
    EXPECT_LE(out.action[0], 2.0 + rs_);
    EXPECT_GE(out.action[1], 9.0 - rs_);
    EXPECT_LE(out.action[1], 9.0);
    // Facing -y: the centre is on the right -> turn right (mirrored).
    out = ex.act(input(nullptr, pose_state(2.0, 1.0, -kPi / 2)));
    EXPECT_EQ(ex.turn_direction(), -1);
    EXPECT_GE(out.action[0], 9.0 - rs_);
    EXPECT_LE(out.action[1], 2.0 + rs_);
  }
  // Just inside the radius: uniform again.
  ex.act(input(nullptr, pose_state(1.0 + 0.79, 1.0, 0.0)));
  EXPECT_FALSE(ex.steering_back());

  // The steer-back policy brings a unicycle back inside the circle and keeps it near.
  planning_test::UnicycleModel plant(0.04, 0.25);
  rp::Explore ex3;
  rs::State s = pose_state(1.5, 0.0, 0.0);  // outside, heading away
  double max_r_late = 0.0;
  for (int k = 0; k < 600; ++k) {
    s = plant.step(s, ex3.act(input(nullptr, s)).action);
    if (k > 150)
      max_r_late = std::max(max_r_late, std::hypot(s[rs::kX], s[rs::kY]));
  }
  EXPECT_LT(max_r_late, 1.6);
}

TEST(PlanningStop, SendsZero) {
  rp::StopController stop;
  const auto out = stop.act(input(nullptr, pose_state(1, 2, 3)));
  EXPECT_EQ(out.action, (rs::Action{0.0, 0.0}));
}
