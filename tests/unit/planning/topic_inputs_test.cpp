// Live topics -> the closed loop: the one conversion of RigidBodyPose / RobotTelemetry (robot
// clock, unwrapped), the recorder's path and the planner's path giving identical states from the
// same topic samples, and the shared step driven by a topic sequence recorded from the simulator
// (through the radio gateway's own telemetry conversion) giving the runner's steps.
#include "roachlab/topic_inputs/topic_inputs.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <cstdint>
#include <limits>
#include <optional>
#include <vector>

#include "roachlab/core/robot_constants.hpp"
#include "roachlab/planning/baselines.hpp"
#include "roachlab/planning/runner.hpp"
#include "roachlab/radio/telemetry_converter.hpp"

namespace rp = roachlab::planning;
namespace rs = roachlab::state;
namespace sim = roachlab::sim;
namespace ti = roachlab::topic_inputs;
using rp::StopReason;

namespace {

constexpr std::int64_t kHostEpochNs = 1'700'000'000'000'000'000;  // a realistic wall clock
constexpr std::uint64_t kWrap = 4294967296ULL;                    // 2^32 us

// One control tick of recorded topics: the newest sample of each, and the tick's host time.
struct TopicTick {
  std::optional<roach::RigidBodyPose> pose;
  std::optional<roach::RobotTelemetry> telemetry;
  std::int64_t now_ns = 0;
};

roach::RigidBodyPose make_pose(std::int64_t receive_ns, double x, double y, double yaw) {
  roach::RigidBodyPose p;
  p.body_id(1);
  p.position_m().x(x);
  p.position_m().y(y);
  p.position_m().z(0.03);
  p.orientation().z(std::sin(yaw / 2));
  p.orientation().w(std::cos(yaw / 2));
  p.tracking_valid(true);
  p.receive_time_ns(receive_ns);
  return p;
}

roach::RobotTelemetry make_telemetry(std::uint32_t robot_us, std::int64_t receive_ns,
                                     double crank) {
  roach::RobotTelemetry t;
  t.robot_id(1);
  t.robot_time_us(robot_us);
  t.gateway_receive_time_ns(receive_ns);
  t.crank_angle_left_rad(crank);
  t.crank_angle_right_rad(-0.5 * crank);
  t.gyro_rad_s().z(0.3);
  t.bemf_left_v(1.25F);
  t.bemf_right_v(-1.25F);
  t.battery_v(3.9F);
  return t;
}

// The planner's path, as PlannerNode::step calls it: convert, assemble, check.
struct PlannerPath {
  ti::TopicSampleConverter converter;
  rp::ClosedLoopStep loop;
  explicit PlannerPath(rp::ClosedLoopSettings s) : loop(std::move(s)) {}
  rp::LoopStep step(const TopicTick& t) {
    return loop.step(converter.inputs(t.pose, t.telemetry, t.now_ns));
  }
};

}  // namespace

TEST(PlanningTopicInputs, RobotClockUnwrapsAndRestarts) {
  ti::RobotClock clock;
  EXPECT_DOUBLE_EQ(clock.seconds(4294967000u), 4294.967);
  EXPECT_NEAR(clock.seconds(200u), 4294.967496, 1e-9);            // wrapped: 496 us later
  EXPECT_NEAR(clock.seconds(200u), 4294.967496, 1e-9);            // the same sample again
  EXPECT_NEAR(clock.seconds(1'000'000'200u), 5294.967496, 1e-9);  // 1000 s on
  // The robot rebooted: its clock restarted, so time goes back (no rate across it).
  EXPECT_NEAR(clock.seconds(50u), 5294.967496 - 1000.00015, 1e-9);
  clock.reset();
  EXPECT_DOUBLE_EQ(clock.seconds(1'000'000u), 1.0);
}

TEST(PlanningTopicInputs, ConvertsTheTopicsOnce) {
  ti::TopicSampleConverter c;
  roach::RigidBodyPose p = make_pose(2'000'000'000, 1.5, -0.25, 0.4);
  p.tracking_valid(false);
  const rs::PoseSample ps = ti::TopicSampleConverter::pose(p);
  EXPECT_DOUBLE_EQ(ps.t, 2.0);
  EXPECT_DOUBLE_EQ(ps.x, 1.5);
  EXPECT_DOUBLE_EQ(ps.y, -0.25);
  EXPECT_DOUBLE_EQ(ps.qz, std::sin(0.2));
  EXPECT_FALSE(ps.valid);
  const roach::RobotTelemetry t = make_telemetry(3'000'000u, 2'050'000'000, 7.0);
  const rp::LoopInputs in = c.inputs(p, t, 2'100'000'000);
  ASSERT_TRUE(in.pose && in.telemetry);
  EXPECT_NEAR(in.pose_age_s, 0.1, 1e-12);        // host clock: now - receive_time_ns
  EXPECT_NEAR(in.telemetry_age_s, 0.05, 1e-12);  // host clock: now - gateway_receive_time_ns
  EXPECT_DOUBLE_EQ(in.telemetry->t, 3.0);        // the robot's clock, not the gateway's
  EXPECT_DOUBLE_EQ(in.telemetry->crank_left_rad, 7.0);
  EXPECT_DOUBLE_EQ(in.telemetry->crank_right_rad, -3.5);
  EXPECT_DOUBLE_EQ(in.telemetry->gyro_z, 0.3);
  EXPECT_DOUBLE_EQ(in.telemetry->bemf_left_v, 1.25);
  EXPECT_FLOAT_EQ(static_cast<float>(in.telemetry->battery_v), 3.9F);
  const rp::LoopInputs none = c.inputs(std::nullopt, std::nullopt, 0);
  EXPECT_FALSE(none.pose);
  EXPECT_FALSE(none.telemetry);

  roach::MotorCommand cmd;
  cmd.mode(roach::DRIVE_VELOCITY);
  cmd.left_rate_hz(4.0F);
  cmd.right_rate_hz(5.5F);
  cmd.expiry_time_ns(1000);
  EXPECT_EQ(ti::executed_action(cmd, 999), (rs::Action{4.0, 5.5}));
  EXPECT_EQ(ti::executed_action(cmd, 1000), (rs::Action{0.0, 0.0}));  // expired
  cmd.mode(roach::DRIVE_STOP);
  EXPECT_EQ(ti::executed_action(cmd, 0), (rs::Action{0.0, 0.0}));
  EXPECT_EQ(ti::executed_action(std::nullopt, 0), (rs::Action{0.0, 0.0}));
}

// A recorded topic sequence with what the live system does to it: the gateway's receive time
// jitters against the robot's sampling, the robot clock wraps, the mocap stalls, tracking drops
// out, the radio stops answering, a reply carries a broken value. The recorder's path and the
// planner's path see the same stops and build bit-identical states on every tick.
TEST(PlanningTopicInputs, RecorderAndPlannerBuildIdenticalStatesFromTheSameTopics) {
  constexpr double kCrankRate = 20.0;  // rad/s on the robot's clock
  std::vector<TopicTick> ticks;
  std::optional<roach::RigidBodyPose> pose;
  std::optional<roach::RobotTelemetry> telemetry;
  for (int k = 0; k < 40; ++k) {
    const std::int64_t tick_ns = kHostEpochNs + k * 100'000'000LL;
    const double t = 0.1 * k;
    if (!(k >= 10 && k <= 13))  // mocap stalled: the newest pose ages
      pose = make_pose(tick_ns - 8'000'000, 0.2 * t, 0.01 * t, 0.05 * t);
    if (k == 16) {
      pose->tracking_valid(false);
    }
    if (!(k >= 20 && k <= 25)) {  // no replies: the newest telemetry ages
      // The robot samples every 100 ms exactly; the reply reaches the host 4-28 ms later.
      const std::uint64_t robot_us = (kWrap - 250'000 + static_cast<std::uint64_t>(k) * 100'000);
      const std::int64_t receive_ns = tick_ns - 30'000'000 + (k * 7 % 25) * 1'000'000;
      telemetry =
          make_telemetry(static_cast<std::uint32_t>(robot_us % kWrap), receive_ns, kCrankRate * t);
      if (k == 30)
        telemetry->gyro_rad_s().x(std::numeric_limits<double>::quiet_NaN());
    }
    ticks.push_back({pose, telemetry, tick_ns});
  }

  ti::RecorderStep recorder;  // the planner's limits: planning::InputLimits{}
  rp::ClosedLoopSettings settings;
  settings.follow_path = false;  // the recorder runs beside the explore mode
  PlannerPath planner(settings);
  int rows = 0, seeds = 0, skips = 0, rates_checked = 0;
  std::vector<StopReason> planner_reasons;
  for (std::size_t k = 0; k < ticks.size(); ++k) {
    const ti::RecorderTick r = recorder.update(ticks[k].pose, ticks[k].telemetry, std::nullopt,
                                               std::nullopt, ticks[k].now_ns);
    const rp::LoopStep p = planner.step(ticks[k]);
    planner_reasons.push_back(p.reason);
    EXPECT_EQ(r.reason, p.reason) << "tick " << k;
    if (r.action == ti::RecordAction::kSkip) {
      ++skips;
      EXPECT_FALSE(p.plan()) << "tick " << k;
      continue;
    }
    ASSERT_TRUE(p.plan()) << "tick " << k << ": " << rp::to_string(p.reason);
    EXPECT_EQ(r.state, p.state) << "tick " << k;  // every value, bit for bit
    if (r.action == ti::RecordAction::kSeed) {
      ++seeds;
      EXPECT_EQ(p.state[rs::kCrankRateL], 0.0);
      continue;
    }
    ++rows;
    // A fresh reply every tick: the crank rate is the travel over the robot's own sampling
    // interval, whatever the receive jitter (and across the clock's wrap between ticks 2 and 3).
    if (k >= 1 && ticks[k].telemetry->robot_time_us() != ticks[k - 1].telemetry->robot_time_us()) {
      EXPECT_NEAR(p.state[rs::kCrankRateL], kCrankRate, 1e-6) << "tick " << k;
      EXPECT_NEAR(p.state[rs::kCrankRateR], -0.5 * kCrankRate, 1e-6) << "tick " << k;
      ++rates_checked;
    }
  }
  EXPECT_EQ(planner_reasons[0], StopReason::kNone);
  EXPECT_EQ(planner_reasons[11], StopReason::kPoseTooOld);  // 208 ms old
  EXPECT_EQ(planner_reasons[16], StopReason::kTrackingInvalid);
  EXPECT_EQ(planner_reasons[22], StopReason::kNone);             // the reply is 322 ms old
  EXPECT_EQ(planner_reasons[23], StopReason::kTelemetryTooOld);  // 422 ms
  EXPECT_EQ(planner_reasons[30], StopReason::kStateNotAvailable);
  EXPECT_GT(rates_checked, 15);
  EXPECT_GT(rows, 20);
  EXPECT_GE(seeds, 4);  // the start and after each gap
  EXPECT_GE(skips, 5);
}

// The simulator's samples published as topics (the mocap service's RigidBodyPose, the radio
// gateway's RobotTelemetry from its own TelemetryConverter, with receive jitter and a robot clock
// about to wrap) and fed to the shared step give the steps run_closed_loop took on the same
// simulator: the same states, segments, stop and executed cost. The recorder's path on the same
// topics gives the same states as rows.
TEST(PlanningTopicInputs, RecordedSimulatorTopicsDriveTheStepLikeTheRunner) {
  sim::Simulator simulator(sim::SimSettings{});
  rp::RunSettings settings;
  settings.start = {-1.0, 0.0, 0.0};
  settings.max_steps = 40;
  settings.sim_seed = 3;
  settings.arena = rp::arena_bounds(simulator.config().arena);
  const rp::Task task = rp::make_task(rp::PathKind::kLeft, rp::to_pose(settings.start));
  rp::DifferentialDrive dd;
  const rp::RunResult run = rp::run_closed_loop(simulator, dd, task, settings);
  ASSERT_EQ(run.stop_reason, StopReason::kStepLimit);
  ASSERT_EQ(run.states.size(), 41u);

  // Replay the run on the simulator and record what the topics would carry.
  roachlab::radio::TelemetryConverter gateway;
  const std::uint32_t clock_offset = static_cast<std::uint32_t>(kWrap - 1'500'000);  // wraps
  auto record = [&](int k) {
    const sim::GroundTruth g = simulator.ground_truth();
    const sim::RobotTelemetry raw = simulator.telemetry();
    const std::int64_t frame_ns = kHostEpochNs + std::llround(g.time * 1e9);
    TopicTick tick;
    roach::RigidBodyPose p;
    p.position_m().x(g.position[0]);
    p.position_m().y(g.position[1]);
    p.position_m().z(g.position[2]);
    p.orientation().w(g.quaternion[0]);
    p.orientation().x(g.quaternion[1]);
    p.orientation().y(g.quaternion[2]);
    p.orientation().z(g.quaternion[3]);
    p.tracking_valid(true);
    p.receive_time_ns(frame_ns);
    tick.pose = p;
    roachlab::protocol::robot::TelemetrySample s;
    s.index = raw.sample_index;
    s.time_us = raw.time_us + clock_offset;
    s.pos_l = raw.posL;
    s.pos_r = raw.posR;
    s.compos_l = raw.composL;
    s.compos_r = raw.composR;
    s.dc_l = raw.dcL;
    s.dc_r = raw.dcR;
    s.gyro_x = raw.gyroX;
    s.gyro_y = raw.gyroY;
    s.gyro_z = raw.gyroZ;
    s.acc_x = raw.accelX;
    s.acc_y = raw.accelY;
    s.acc_z = raw.accelZ;
    s.bemf_l = raw.bemfL;
    s.bemf_r = raw.bemfR;
    s.vbatt = raw.vBatt;
    roachlab::radio::TelemetryContext ctx;
    ctx.receive_time_ns = frame_ns + (3 + k * 11 % 17) * 1'000'000LL;  // radio jitter
    tick.telemetry = gateway.convert(s, ctx);
    tick.now_ns = frame_ns + 25'000'000;
    return tick;
  };
  std::vector<TopicTick> settle, steps;
  simulator.reset(settings.sim_seed, settings.start);
  for (int k = 0; k < settings.settle_steps; ++k) {
    settle.push_back(record(100 + k));
    simulator.stop_motors();
    simulator.advance(settings.control_period);
  }
  for (std::size_t k = 0; k < run.states.size(); ++k) {
    steps.push_back(record(static_cast<int>(k)));
    if (k < run.applied.size()) {
      simulator.set_velocity_setpoint(rp::setpoint_counts_per_ms(run.applied[k][0]),
                                      rp::setpoint_counts_per_ms(run.applied[k][1]));
      simulator.advance_ticks(100);
    }
  }

  // The planner's path on the recorded topics.
  PlannerPath planner(rp::closed_loop_settings(settings));
  planner.loop.set_task(task);
  ti::RecorderStep recorder;
  for (const TopicTick& t : settle) {
    EXPECT_TRUE(
        planner.loop.assemble(planner.converter.inputs(t.pose, t.telemetry, t.now_ns)).ok());
    EXPECT_EQ(recorder.update(t.pose, t.telemetry, std::nullopt, std::nullopt, t.now_ns).action,
              ti::RecordAction::kSeed);
  }
  for (std::size_t k = 0; k < steps.size(); ++k) {
    const rp::LoopStep s = planner.step(steps[k]);
    const ti::RecorderTick row = recorder.update(steps[k].pose, steps[k].telemetry, std::nullopt,
                                                 std::nullopt, steps[k].now_ns);
    ASSERT_EQ(row.action, ti::RecordAction::kRow) << "step " << k;
    EXPECT_EQ(row.state, s.state) << "step " << k;
    const rs::State& expected = run.states[k];
    for (int i = 0; i < rs::kStateDim; ++i) {
      // Float topics (back-EMF, battery) and a 1.7e9 s host clock (velocity): 1e-5 relative.
      const double tol = 1e-5 * std::max(1.0, std::abs(expected[static_cast<std::size_t>(i)]));
      EXPECT_NEAR(s.state[static_cast<std::size_t>(i)], expected[static_cast<std::size_t>(i)], tol)
          << "step " << k << " " << rs::state_name(i);
    }
    EXPECT_EQ(s.segment, run.segments[k]) << "step " << k;
    if (k + 1 < steps.size())
      EXPECT_TRUE(s.plan()) << "step " << k << ": " << rp::to_string(s.reason);
    else
      EXPECT_EQ(s.reason, run.stop_reason);
  }
  // Moving legs: the crank rates were compared, not zeros.
  EXPECT_GT(std::abs(run.states[20][rs::kCrankRateL]), 2 * roachlab::kPi);
  ASSERT_EQ(planner.loop.executed().size(), run.trajectory.size());
  EXPECT_NEAR(planner.loop.executed_cost().mean(), run.cost.mean(), 1e-6);
}
