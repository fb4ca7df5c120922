// The closed-loop step shared by the runner and the planner service: every stop reason on
// hand-built inputs, the gating boundaries, the rates after a gap, the executed trajectory, and
// run_closed_loop driving it.
#include "roachlab/planning/closed_loop.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <limits>

#include "roachlab/planning/baselines.hpp"
#include "roachlab/planning/runner.hpp"

namespace rp = roachlab::planning;
namespace rs = roachlab::state;
namespace sim = roachlab::sim;
using rp::StopReason;

namespace {

rs::PoseSample pose_at(double t, double x, double y = 0.0) {
  rs::PoseSample p;
  p.t = t;
  p.x = x;
  p.y = y;
  p.z = 0.02;
  return p;  // identity orientation: yaw 0
}

rs::TelemetrySample telemetry_at(double t, double crank) {
  rs::TelemetrySample s;
  s.t = t;
  s.crank_left_rad = crank;
  s.crank_right_rad = 0.5 * crank;
  s.battery_v = 3.9;
  return s;
}

rp::LoopInputs fresh(double t, double x, double y = 0.0) {
  rp::LoopInputs in;
  in.pose = pose_at(t, x, y);
  in.pose_age_s = 0.01;
  in.telemetry = telemetry_at(t, 10.0 * t);
  in.telemetry_age_s = 0.05;
  return in;
}

// A straight 2 m path along +x from the origin.
rp::Task straight_task() {
  rp::Task task;
  task.path = rp::Path({{0.0, 0.0}, {2.0, 0.0}});
  return task;
}

}  // namespace

TEST(PlanningClosedLoop, StopReasonTexts) {
  // The texts the planner publishes (PlannerStatus.stop_reason); system tests compare them.
  EXPECT_EQ(rp::to_string(StopReason::kNone), "");
  EXPECT_EQ(rp::to_string(StopReason::kModeStop), "mode stop");
  EXPECT_EQ(rp::to_string(StopReason::kNoPose), "no pose yet");
  EXPECT_EQ(rp::to_string(StopReason::kPoseTooOld), "pose older than 200 ms");
  EXPECT_EQ(rp::to_string(StopReason::kTrackingInvalid), "mocap tracking invalid");
  EXPECT_EQ(rp::to_string(StopReason::kNoTelemetry), "no telemetry yet");
  EXPECT_EQ(rp::to_string(StopReason::kTelemetryTooOld), "telemetry too old");
  EXPECT_EQ(rp::to_string(StopReason::kStateNotAvailable), "state not available");
  EXPECT_EQ(rp::to_string(StopReason::kWaitingForPath), "waiting for a path");
  EXPECT_EQ(rp::to_string(StopReason::kPathFinished), "path finished");
  EXPECT_EQ(rp::to_string(StopReason::kLeftArena), "robot left the arena");
  EXPECT_EQ(rp::to_string(StopReason::kStepLimit), "step limit");
  EXPECT_EQ(rp::to_string(StopReason::kShuttingDown), "planner shutting down");
  // The pose limit in the text is the one in force.
  EXPECT_EQ(rp::to_string(StopReason::kPoseTooOld, rp::InputLimits{0.5, 0.35}),
            "pose older than 500 ms");

  EXPECT_TRUE(rp::is_input_fault(StopReason::kPoseTooOld));
  EXPECT_TRUE(rp::is_input_fault(StopReason::kTrackingInvalid));
  EXPECT_TRUE(rp::is_input_fault(StopReason::kTelemetryTooOld));
  EXPECT_TRUE(rp::is_input_fault(StopReason::kStateNotAvailable));
  EXPECT_FALSE(rp::is_input_fault(StopReason::kNoPose));  // before anything started
  EXPECT_FALSE(rp::is_input_fault(StopReason::kPathFinished));
  EXPECT_TRUE(rp::is_normal_stop(StopReason::kPathFinished));
  EXPECT_TRUE(rp::is_normal_stop(StopReason::kStepLimit));
  EXPECT_TRUE(rp::is_normal_stop(StopReason::kWaitingForPath));
  EXPECT_TRUE(rp::is_normal_stop(StopReason::kModeStop));
  EXPECT_FALSE(rp::is_normal_stop(StopReason::kLeftArena));
  EXPECT_FALSE(rp::is_normal_stop(StopReason::kPoseTooOld));
  EXPECT_FALSE(rp::is_normal_stop(StopReason::kNoTelemetry));

  // A newcomer waiting for its first inputs writes nothing (a hot standby keeps driving); once it
  // has commanded, or for any other reason, the stop is written.
  EXPECT_TRUE(rp::withholds_command(StopReason::kNoPose, false));
  EXPECT_TRUE(rp::withholds_command(StopReason::kNoTelemetry, false));
  EXPECT_FALSE(rp::withholds_command(StopReason::kNoPose, true));
  EXPECT_FALSE(rp::withholds_command(StopReason::kNoTelemetry, true));
  for (const auto r : {StopReason::kModeStop, StopReason::kPoseTooOld, StopReason::kTrackingInvalid,
                       StopReason::kTelemetryTooOld, StopReason::kStateNotAvailable,
                       StopReason::kWaitingForPath, StopReason::kPathFinished,
                       StopReason::kLeftArena, StopReason::kStepLimit, StopReason::kShuttingDown}) {
    EXPECT_FALSE(rp::withholds_command(r, false)) << rp::to_string(r);
  }
}

TEST(PlanningClosedLoop, EachInputStopReason) {
  rp::ClosedLoopStep loop;
  loop.set_task(straight_task());
  EXPECT_EQ(loop.step(fresh(0.0, 0.1)).reason, StopReason::kNone);

  rp::LoopInputs in = fresh(0.1, 0.12);
  in.pose.reset();
  EXPECT_EQ(loop.step(in).reason, StopReason::kNoPose);

  in = fresh(0.2, 0.14);
  in.pose_age_s = 0.25;
  EXPECT_EQ(loop.step(in).reason, StopReason::kPoseTooOld);
  in.pose_age_s = std::numeric_limits<double>::quiet_NaN();  // a broken clock is not fresh
  EXPECT_EQ(loop.step(in).reason, StopReason::kPoseTooOld);
  in.pose_age_s = 0.2;  // at the limit: still usable
  EXPECT_EQ(loop.step(in).reason, StopReason::kNone);

  in = fresh(0.3, 0.16);
  in.pose->valid = false;
  EXPECT_EQ(loop.step(in).reason, StopReason::kTrackingInvalid);
  in.pose_age_s = 0.3;  // both wrong: the age is checked first, as the planner always did
  EXPECT_EQ(loop.step(in).reason, StopReason::kPoseTooOld);

  in = fresh(0.4, 0.18);
  in.telemetry.reset();
  EXPECT_EQ(loop.step(in).reason, StopReason::kNoTelemetry);

  in = fresh(0.5, 0.2);
  in.telemetry_age_s = 0.36;
  EXPECT_EQ(loop.step(in).reason, StopReason::kTelemetryTooOld);
  in.telemetry_age_s = 0.35;
  EXPECT_EQ(loop.step(in).reason, StopReason::kNone);

  in = fresh(0.6, 0.22);
  in.telemetry->gyro_z = std::numeric_limits<double>::quiet_NaN();
  EXPECT_EQ(loop.step(in).reason, StopReason::kStateNotAvailable);
  in = fresh(0.7, std::numeric_limits<double>::infinity());
  EXPECT_EQ(loop.step(in).reason, StopReason::kStateNotAvailable);

  // Limits come from the settings.
  rp::ClosedLoopSettings strict;
  strict.inputs.max_pose_age_s = 0.05;
  strict.follow_path = false;
  rp::ClosedLoopStep strict_loop(strict);
  in = fresh(0.0, 0.0);
  in.pose_age_s = 0.06;
  EXPECT_EQ(strict_loop.step(in).reason, StopReason::kPoseTooOld);
  rp::ClosedLoopSettings zero_limit;
  zero_limit.inputs.max_pose_age_s = 0.0;
  EXPECT_THROW(rp::ClosedLoopStep{zero_limit}, std::invalid_argument);
  rp::ClosedLoopSettings negative_steps;
  negative_steps.max_steps = -1;
  EXPECT_THROW(rp::ClosedLoopStep{negative_steps}, std::invalid_argument);
}

TEST(PlanningClosedLoop, EachPathStopReason) {
  // No path yet.
  rp::ClosedLoopStep waiting;
  EXPECT_EQ(waiting.step(fresh(0.0, 0.0)).reason, StopReason::kWaitingForPath);
  // Exploration needs none.
  rp::ClosedLoopSettings explore;
  explore.follow_path = false;
  EXPECT_EQ(rp::ClosedLoopStep(explore).step(fresh(0.0, 0.0)).reason, StopReason::kNone);

  // Finished: within the tolerance of the goal.
  rp::ClosedLoopStep loop;
  loop.set_task(straight_task());
  EXPECT_TRUE(loop.step(fresh(0.0, 0.5)).plan());
  const rp::LoopStep done = loop.step(fresh(0.1, 1.95));
  EXPECT_EQ(done.reason, StopReason::kPathFinished);
  EXPECT_TRUE(done.finished);
  EXPECT_TRUE(done.run_ended);
  const rp::LoopStep again = loop.step(fresh(0.2, 1.96));
  EXPECT_EQ(again.reason, StopReason::kPathFinished);
  EXPECT_FALSE(again.run_ended);  // once per path

  // Left the arena (shrunk by the margin).
  rp::ClosedLoopSettings arena;
  arena.arena = rp::ArenaBounds{-1.0, 1.0, -1.0, 1.0};
  arena.arena_margin = 0.1;
  rp::ClosedLoopStep in_arena(arena);
  in_arena.set_task(straight_task());
  EXPECT_TRUE(in_arena.step(fresh(0.0, 0.5)).plan());
  const rp::LoopStep out = in_arena.step(fresh(0.1, 0.95));
  EXPECT_EQ(out.reason, StopReason::kLeftArena);
  EXPECT_TRUE(out.off_arena);
  EXPECT_FALSE(out.run_ended);  // back inside, it plans again
  EXPECT_TRUE(in_arena.step(fresh(0.2, 0.5)).plan());

  // Step limit: planned steps on the current path.
  rp::ClosedLoopSettings limited;
  limited.max_steps = 3;
  rp::ClosedLoopStep steps(limited);
  steps.set_task(straight_task());
  for (int k = 0; k < 3; ++k)
    EXPECT_TRUE(steps.step(fresh(0.1 * k, 0.1 + 0.01 * k)).plan()) << k;
  const rp::LoopStep limit = steps.step(fresh(0.3, 0.14));
  EXPECT_EQ(limit.reason, StopReason::kStepLimit);
  EXPECT_TRUE(limit.run_ended);
  EXPECT_EQ(steps.planned_steps(), 3);
  // A new path starts the count again.
  steps.set_task(straight_task());
  EXPECT_TRUE(steps.step(fresh(0.4, 0.15)).plan());

  // Finished and off the arena at once: finished is the reason, both flags are reported.
  rp::ClosedLoopSettings edge;
  edge.arena = rp::ArenaBounds{-3.0, 1.9, -1.0, 1.0};
  rp::ClosedLoopStep both(edge);
  both.set_task(straight_task());
  const rp::LoopStep b = both.step(fresh(0.0, 1.95));
  EXPECT_EQ(b.reason, StopReason::kPathFinished);
  EXPECT_TRUE(b.off_arena);
  // Finishing need not stop (the runner's stop_when_finished = false).
  edge.stop_when_finished = false;
  edge.arena.reset();
  rp::ClosedLoopStep going_on(edge);
  going_on.set_task(straight_task());
  const rp::LoopStep g = going_on.step(fresh(0.0, 1.95));
  EXPECT_TRUE(g.plan());
  EXPECT_TRUE(g.finished);
}

TEST(PlanningClosedLoop, RatesRestartAfterAnInputStop) {
  rp::ClosedLoopStep loop;
  loop.set_task(straight_task());
  const rp::AssembledState first = loop.assemble(fresh(0.0, 0.1));
  ASSERT_TRUE(first.ok());
  EXPECT_FALSE(first.rates_defined);
  const rp::AssembledState second = loop.assemble(fresh(0.1, 0.12));
  ASSERT_TRUE(second.ok());
  EXPECT_TRUE(second.rates_defined);
  EXPECT_NEAR(second.state[rs::kVx], 0.2, 1e-9);           // 0.02 m in 0.1 s
  EXPECT_NEAR(second.state[rs::kCrankRateL], 10.0, 1e-9);  // 1 rad in 0.1 s
  EXPECT_NEAR(second.state[rs::kCrankRateR], 5.0, 1e-9);
  rp::LoopInputs stale = fresh(0.2, 0.14);
  stale.telemetry_age_s = 1.0;
  EXPECT_EQ(loop.assemble(stale).reason, StopReason::kTelemetryTooOld);
  // After the gap: no difference across it (zero rates), defined again a tick later.
  const rp::AssembledState after = loop.assemble(fresh(0.5, 0.3));
  ASSERT_TRUE(after.ok());
  EXPECT_FALSE(after.rates_defined);
  EXPECT_EQ(after.state[rs::kVx], 0.0);
  EXPECT_EQ(after.state[rs::kCrankRateL], 0.0);
  EXPECT_NEAR(loop.assemble(fresh(0.6, 0.31)).state[rs::kVx], 0.1, 1e-9);
}

TEST(PlanningClosedLoop, ExecutedTrajectoryAndInterruptions) {
  rp::ClosedLoopSettings settings;
  settings.arena = rp::ArenaBounds{-1.0, 1.0, -1.0, 1.0};
  rp::ClosedLoopStep loop(settings);
  loop.set_task(straight_task());
  EXPECT_FALSE(loop.run_in_progress());
  EXPECT_TRUE(loop.step(fresh(0.0, 0.1)).plan());
  EXPECT_TRUE(loop.run_in_progress());
  EXPECT_TRUE(loop.step(fresh(0.1, 0.2)).plan());
  rp::LoopInputs lost = fresh(0.2, 0.3);
  lost.pose->valid = false;
  EXPECT_EQ(loop.step(lost).reason, StopReason::kTrackingInvalid);  // nothing recorded
  EXPECT_EQ(loop.executed().size(), 2u);
  EXPECT_EQ(loop.step(fresh(0.3, 1.2)).reason, StopReason::kLeftArena);  // recorded once
  EXPECT_EQ(loop.step(fresh(0.4, 1.3)).reason, StopReason::kLeftArena);
  EXPECT_EQ(loop.executed().size(), 3u);
  EXPECT_DOUBLE_EQ(loop.executed().back().x, 1.2);
  EXPECT_TRUE(loop.step(fresh(0.5, 0.9)).plan());  // carried back in
  EXPECT_EQ(loop.executed().size(), 4u);
  EXPECT_EQ(loop.planned_steps(), 3);
  // The cost is the paper's on exactly these poses.
  const rp::PathCostSummary c = loop.executed_cost();
  const rp::PathCostSummary expected =
      rp::executed_path_cost(loop.task()->path, loop.executed(), loop.task()->weights);
  EXPECT_EQ(c.points, 4);
  EXPECT_DOUBLE_EQ(c.mean(), expected.mean());
  // A new path clears it.
  loop.set_task(straight_task());
  EXPECT_TRUE(loop.executed().empty());
  EXPECT_FALSE(loop.run_in_progress());
}

TEST(PlanningClosedLoop, ALongRunKeepsABoundedRecordAndTheWholeCost) {
  // An hour at 10 Hz: the plot record stays bounded (the planner service's memory stays flat,
  // tests/soak), the cost is still over every pose.
  rp::ClosedLoopStep loop;
  loop.set_task(straight_task());
  std::vector<rp::Pose2> all;
  const int n = 36000;
  for (int i = 0; i < n; ++i) {
    const double x = 1.9 * i / n, y = 0.05 * std::sin(i * 0.01);
    const rp::LoopStep r = loop.step(fresh(0.1 * i, x, y));
    ASSERT_TRUE(r.plan()) << i;
    all.push_back(r.pose);
  }
  EXPECT_EQ(loop.executed_count(), static_cast<std::size_t>(n));
  EXPECT_LT(loop.executed().size(), rp::ClosedLoopStep::kExecutedKept);
  EXPECT_GT(loop.executed().size(), rp::ClosedLoopStep::kExecutedKept / 4);
  EXPECT_DOUBLE_EQ(loop.executed().front().x, all.front().x);  // thinned, not cut: start kept
  EXPECT_GT(loop.executed().back().x, 1.85);                   // and the recent end
  const auto whole = rp::executed_path_cost(loop.task()->path, all, loop.task()->weights);
  EXPECT_EQ(loop.executed_cost().points, n);
  EXPECT_DOUBLE_EQ(loop.executed_cost().total, whole.total);
}

TEST(PlanningClosedLoop, RunnerDrivesTheSharedStep) {
  // run_closed_loop is a ClosedLoopStep fed by the simulator: its result is the step's view.
  sim::Simulator simulator(sim::SimSettings{});
  rp::RunSettings settings;
  settings.start = {-1.0, 0.0, 0.0};
  settings.max_steps = 30;
  settings.arena = rp::arena_bounds(simulator.config().arena);
  const rp::Task task = rp::make_task(rp::PathKind::kStraight, rp::to_pose(settings.start));
  rp::DifferentialDrive dd;
  const rp::RunResult r = rp::run_closed_loop(simulator, dd, task, settings);
  EXPECT_EQ(r.stop_reason, StopReason::kStepLimit);
  EXPECT_EQ(r.steps, 30);
  ASSERT_EQ(r.states.size(), 31u);
  ASSERT_EQ(r.trajectory.size(), r.states.size());  // one executed pose per state
  for (std::size_t k = 0; k < r.states.size(); ++k) {
    EXPECT_DOUBLE_EQ(r.trajectory[k].x, r.states[k][rs::kX]);
    EXPECT_DOUBLE_EQ(r.trajectory[k].yaw, rs::yaw_of(r.states[k]));
  }
  EXPECT_EQ(r.cost.points, 31);

  // A path that ends inside the run: the finishing state is the last one, the reason the enum.
  rp::Task short_task;
  short_task.path = rp::Path({{-1.0, 0.0}, {-0.75, 0.0}});
  settings.max_steps = 100;
  const rp::RunResult f = rp::run_closed_loop(simulator, dd, short_task, settings);
  EXPECT_EQ(f.stop_reason, StopReason::kPathFinished);
  EXPECT_TRUE(f.finished);
  EXPECT_LT(f.steps, 100);
  EXPECT_EQ(f.trajectory.size(), f.states.size());
}
