// Every IDL type's JSON encoder: the output parses as JSON (the project's RFC 8259 reader,
// core/json_value.hpp), numbers come back bit-identical, enums by name, sequences as arrays, images
// without pixels.

#include "roachlab/monitor/json.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <limits>

#include "roachlab/core/json_value.hpp"  // the project's JSON reader

namespace {
using namespace roachlab::monitor;
namespace json = roachlab::json;

json::Value parse(const std::string& text) {
  return json::parse(text, "encoder output");
}

TEST(Json, MotorCommandRoundTripsEveryField) {
  roach::MotorCommand c;
  c.robot_id(7);
  c.sequence_number(4294967295u);
  c.issue_time_ns(1700000000123456789LL);
  c.expiry_time_ns(-5);
  c.mode(roach::DRIVE_VELOCITY);
  c.left_rate_hz(0.1f);
  c.right_rate_hz(-3.4028235e38f);
  c.source("planner@lab \"x\"\n");
  const auto v = parse(to_json(c));
  EXPECT_EQ(v.at("robot_id").as_number("id"), 7);
  EXPECT_EQ(v.at("sequence_number").as_number("seq"), 4294967295.0);
  EXPECT_EQ(v.at("mode").as_string("mode"), "DRIVE_VELOCITY");
  EXPECT_EQ(static_cast<float>(v.at("left_rate_hz").as_number("l")), 0.1f);
  EXPECT_EQ(static_cast<float>(v.at("right_rate_hz").as_number("r")), -3.4028235e38f);
  EXPECT_EQ(v.at("source").as_string("s"), "planner@lab \"x\"\n");
  EXPECT_EQ(v.at("expiry_time_ns").as_number("e"), -5);
  // int64 nanoseconds are printed exactly (a double would lose the last digits).
  EXPECT_NE(to_json(c).find("\"issue_time_ns\":1700000000123456789"), std::string::npos);
}

TEST(Json, DoublesRoundTripExactlyAndNonFiniteIsNull) {
  roach::RigidBodyPose p;
  p.body_id(3);
  p.name("roach");
  p.position_m().x(0.1);
  p.position_m().y(1.0 / 3.0);
  p.position_m().z(-2.2250738585072014e-308);
  p.orientation().w(std::numeric_limits<double>::quiet_NaN());
  p.orientation().x(std::numeric_limits<double>::infinity());
  p.tracking_valid(true);
  p.frame(roach::FRAME_MOCAP_Y_UP);
  const auto v = parse(to_json(p));
  const auto& pos = v.at("position_m");
  EXPECT_EQ(pos.at("x").as_number("x"), 0.1);
  EXPECT_EQ(pos.at("y").as_number("y"), 1.0 / 3.0);
  EXPECT_EQ(pos.at("z").as_number("z"), -2.2250738585072014e-308);
  EXPECT_TRUE(v.at("orientation").at("w").is_null());
  EXPECT_TRUE(v.at("orientation").at("x").is_null());
  EXPECT_TRUE(v.at("tracking_valid").as_bool("t"));
  EXPECT_EQ(v.at("frame").as_string("f"), "FRAME_MOCAP_Y_UP");
}

TEST(Json, CameraImagePrintsTheByteCountUnlessFull) {
  roach::CameraImage img;
  img.camera_id(1);
  img.width(4);
  img.height(2);
  img.encoding(roach::IMAGE_MONO8);
  img.data(std::vector<uint8_t>{0, 1, 2, 3, 250, 251, 252, 255});
  const auto brief = parse(to_json(img));
  EXPECT_EQ(brief.at("data_bytes").as_number("n"), 8);
  EXPECT_EQ(brief.find("data"), nullptr);
  EXPECT_EQ(brief.at("encoding").as_string("e"), "IMAGE_MONO8");
  const auto full = parse(to_json(img, JsonSettings{true}));
  const auto& bytes = full.at("data").as_array("data");
  ASSERT_EQ(bytes.size(), 8u);
  EXPECT_EQ(bytes[4].as_number("b"), 250);
}

TEST(Json, SequencesAreArrays) {
  roach::TerrainFeatures f;
  f.features({0.5f, -1.25f, 1.0f});
  f.extractor("texture/1+proj5");
  auto v = parse(to_json(f));
  ASSERT_EQ(v.at("features").as_array("f").size(), 3u);
  EXPECT_EQ(v.at("features").as_array("f")[1].as_number("x"), -1.25);

  roach::PathSpec s;
  s.name("zigzag");
  roach::Point2 a, b;
  a.x(1);
  b.y(2.5);
  s.waypoints({a, b});
  s.weights().heading(0.25f);
  v = parse(to_json(s));
  ASSERT_EQ(v.at("waypoints").as_array("w").size(), 2u);
  EXPECT_EQ(v.at("waypoints").as_array("w")[1].at("y").as_number("y"), 2.5);
  EXPECT_EQ(v.at("weights").at("heading").as_number("h"), 0.25);

  roach::PlannerStatus ps;
  ps.mode(roach::PLANNER_DIFF_DRIVE);
  ps.best_actions(std::vector<roach::ActionPair>(3));
  ps.predicted_trajectory(std::vector<roach::Pose2>(4));
  ps.stop_reason("pose older than 200 ms");
  v = parse(to_json(ps));
  EXPECT_EQ(v.at("mode").as_string("m"), "PLANNER_DIFF_DRIVE");
  EXPECT_EQ(v.at("best_actions").as_array("a").size(), 3u);
  EXPECT_EQ(v.at("predicted_trajectory").as_array("t").size(), 4u);

  roach::ServiceStatus st;
  st.service("mocap@lab");
  st.state(roach::SERVICE_FAILSAFE);
  roach::Counter c;
  c.name("frames_ok");
  c.value(18446744073709551615ull);
  st.counters({c});
  const std::string text = to_json(st);
  v = parse(text);
  EXPECT_EQ(v.at("state").as_string("s"), "SERVICE_FAILSAFE");
  EXPECT_NE(text.find("\"value\":18446744073709551615"), std::string::npos);
}

TEST(Json, TheRemainingTypesParse) {
  roach::RobotTelemetry t;
  t.gyro_rad_s().z(1.5);
  t.raw_duty_left(-3800);
  t.rssi_dbm(-40);
  auto v = parse(to_json(t));
  EXPECT_EQ(v.at("gyro_rad_s").at("z").as_number("z"), 1.5);
  EXPECT_EQ(v.at("raw_duty_left").as_number("d"), -3800);

  roach::SimGroundTruth g;
  g.terrain("gravel");
  g.velocity_m_s().x(0.25);
  v = parse(to_json(g));
  EXPECT_EQ(v.at("terrain").as_string("t"), "gravel");
  EXPECT_EQ(v.at("velocity_m_s").at("x").as_number("x"), 0.25);

  roach::SimControl s;
  s.seed(42);
  s.start().yaw(-1.5);
  v = parse(to_json(s));
  EXPECT_EQ(v.at("start").at("yaw").as_number("y"), -1.5);
  EXPECT_EQ(v.at("seed").as_number("s"), 42);
}

TEST(Json, AnUnknownEnumValueFromANewerPeerPrintsAsItsNumber) {
  roach::MotorCommand c;
  c.mode(static_cast<roach::DriveMode>(9));
  EXPECT_EQ(parse(to_json(c)).at("mode").as_number("m"), 9);
}

TEST(Json, ControlCharactersAreEscaped) {
  EXPECT_EQ(json_string(std::string("a\x01"
                                    "b\\",
                                    4)),
            "\"a\\u0001b\\\\\"");
  EXPECT_EQ(json_number(0.1), "0.10000000000000001");
  EXPECT_EQ(json_number(0.1f), "0.100000001");
}

}  // namespace
