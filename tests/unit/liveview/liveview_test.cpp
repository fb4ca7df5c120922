// roachlab_liveview: the Foxglove WebSocket protocol pieces (server messages, client requests,
// subscription rules), the JSON reader that parses client requests from the network, and the
// derived views (throttling, trail, paths, status). The protocol over a real socket against
// Foxglove's own client is tests/system/live_view_test.sh.
#include <gtest/gtest.h>

#include <cmath>
#include <string>

#include "roachlab/core/json_value.hpp"
#include "roachlab/liveview/foxglove_protocol.hpp"
#include "roachlab/liveview/views.hpp"

namespace {

namespace lv = roachlab::liveview;
namespace json = roachlab::json;

// Parses what the bridge sends, with the project's JSON reader.
json::Value parsed(const std::string& text) {
  return json::parse(text, "test");
}

TEST(FoxgloveProtocol, ClientRequests) {
  const auto sub =
      lv::parse_client_message(R"({"op":"subscribe","subscriptions":[{"id":7,"channelId":2}]})");
  ASSERT_TRUE(std::holds_alternative<lv::Subscribe>(sub));
  EXPECT_EQ(std::get<lv::Subscribe>(sub).subscriptions.at(0), std::make_pair(7u, 2u));
  const auto unsub = lv::parse_client_message(R"({"op":"unsubscribe","subscriptionIds":[7,8]})");
  ASSERT_TRUE(std::holds_alternative<lv::Unsubscribe>(unsub));
  EXPECT_EQ(std::get<lv::Unsubscribe>(unsub).subscription_ids.size(), 2u);
  const auto other = lv::parse_client_message(R"({"op":"getParameters","parameterNames":[]})");
  ASSERT_TRUE(std::holds_alternative<lv::Unsupported>(other));
  EXPECT_EQ(std::get<lv::Unsupported>(other).op, "getParameters");
  for (const char* bad :
       {"[]", "{}", R"({"op":3})", R"({"op":"subscribe"})",
        R"({"op":"subscribe","subscriptions":[{"id":-1,"channelId":2}]})",
        R"({"op":"subscribe","subscriptions":[{"id":1.5,"channelId":2}]})",
        R"({"op":"subscribe","subscriptions":[{"id":1}]})",
        R"({"op":"unsubscribe","subscriptionIds":["1"]})", "not json", "{\"op\":", "[[[[[[[["})
    EXPECT_THROW(lv::parse_client_message(bad), std::invalid_argument) << bad;
}

TEST(FoxgloveProtocol, SubscriptionRules) {
  std::map<std::uint32_t, lv::ChannelSpec> advertised{{1, {}}, {2, {}}};
  lv::Subscriptions s;
  EXPECT_EQ(s.add(10, 1, advertised), "");
  EXPECT_NE(s.add(10, 2, advertised), "");  // id in use
  EXPECT_NE(s.add(11, 1, advertised), "");  // channel already subscribed
  EXPECT_NE(s.add(12, 9, advertised), "");  // not advertised
  EXPECT_EQ(s.on_channel(1), 10u);
  EXPECT_FALSE(s.on_channel(2));
  EXPECT_EQ(s.remove(10), 1u);  // the channel it was on
  EXPECT_FALSE(s.remove(10));   // no longer active
  EXPECT_FALSE(s.on_channel(1));
  EXPECT_EQ(s.add(10, 2, advertised), "");  // reusable after unsubscribing
}

TEST(FoxgloveProtocol, ServerMessages) {
  const auto info = parsed(lv::server_info_json("roachlab \"x\"", "42"));
  EXPECT_EQ(info.at("op").as_string("op"), "serverInfo");
  EXPECT_EQ(info.at("name").as_string("name"), "roachlab \"x\"");
  EXPECT_TRUE(info.at("capabilities").as_array("c").empty());
  const auto adv =
      parsed(lv::advertise_json({{3, "roach/rigid_body_pose", "cdr", "roach::RigidBodyPose",
                                  "module roach {\n};", "omgidl"}}));
  const auto& ch = adv.at("channels").as_array("c").at(0);
  EXPECT_EQ(ch.at("id").as_number("id"), 3);
  EXPECT_EQ(ch.at("schema").as_string("s"), "module roach {\n};");
  EXPECT_EQ(ch.at("schemaEncoding").as_string("s"), "omgidl");
  const std::uint8_t payload[] = {0xAA, 0xBB};
  const std::string frame = lv::message_data(0x01020304, 0x1122334455667788ull, payload, 2);
  ASSERT_EQ(frame.size(), 15u);
  EXPECT_EQ(frame[0], '\x01');
  EXPECT_EQ(frame.substr(1, 4), std::string("\x04\x03\x02\x01", 4));
  EXPECT_EQ(frame.substr(5, 8), std::string("\x88\x77\x66\x55\x44\x33\x22\x11", 8));
  EXPECT_EQ(frame.substr(13), std::string("\xAA\xBB", 2));
}

roach::RigidBodyPose pose_at(double x, double y) {
  roach::RigidBodyPose p;
  p.tracking_valid(true);
  p.position_m().x(x);
  p.position_m().y(y);
  p.orientation().w(1);
  p.receive_time_ns(5);
  return p;
}

TEST(LiveView, RobotAndTrailAreThrottledAndSpaced) {
  lv::LiveView view;  // robot <= 30 Hz, trail <= 5 Hz, a trail point per cm
  int robot = 0, trail = 0;
  for (int i = 0; i < 100; ++i) {  // 1 s at 100 Hz, 1 mm per step
    for (const auto& m : view.on_pose(pose_at(0.001 * i, 0), i * 10'000'000ll)) {
      robot += m.topic == "roachlab/view/robot";
      trail += m.topic == "roachlab/view/trail";
    }
  }
  EXPECT_LE(robot, 31);  // at most 30 Hz: with a pose every 10 ms, every 4th (25)
  EXPECT_GE(robot, 24);
  EXPECT_NEAR(trail, 5, 1);
  EXPECT_NEAR(view.trail_size(), 10, 1);  // 0.1 m in 1 cm steps (the first point included)
  roach::RigidBodyPose lost = pose_at(5, 5);
  lost.tracking_valid(false);
  EXPECT_TRUE(view.on_pose(lost, 2'000'000'000).empty());
  const auto robot_view = parsed(view.latest("roachlab/view/robot")->json);
  EXPECT_NEAR(robot_view.at("pose").at("position").at("x").as_number("x"), 0.099, 0.011);
  EXPECT_EQ(robot_view.at("frame_id").as_string("f"), "world");
}

TEST(LiveView, PathsAreFoxglovePosesInTheWorldFrame) {
  lv::LiveView view;
  roach::PlannerPath path;
  for (auto [x, y] : {std::pair{0.0, 0.0}, {1.0, 0.0}, {1.0, 1.0}}) {
    roach::Point2 p;
    p.x(x);
    p.y(y);
    path.waypoints().push_back(p);
  }
  const auto out = view.on_planner_path(path, 0);
  ASSERT_EQ(out.size(), 1u);
  const auto j = parsed(out[0].json);
  const auto& poses = j.at("poses").as_array("poses");
  ASSERT_EQ(poses.size(), 3u);
  // Heading along the path: +x for the first, +y (yaw 90 deg: qz = qw) for the last two.
  EXPECT_NEAR(poses[0].at("orientation").at("z").as_number("z"), 0, 1e-9);
  EXPECT_NEAR(poses[2].at("orientation").at("z").as_number("z"), std::sqrt(0.5), 1e-6);
  EXPECT_TRUE(view.latest("roachlab/view/desired_path"));

  roach::PlannerStatus s;
  s.planner("mppi");
  s.active(true);
  roach::Pose2 q;
  q.x(0.5);
  s.predicted_trajectory().push_back(q);
  bool predicted = false;
  for (const auto& m : view.on_planner_status(s, 0))
    predicted |= m.topic == "roachlab/view/predicted_trajectory";
  EXPECT_TRUE(predicted);
}

TEST(LiveView, StatusShowsEveryServiceAndTheSilentOnes) {
  lv::LiveViewSettings settings;
  settings.service_timeout_s = 2;
  lv::LiveView view(settings);
  roach::ServiceStatus gw;
  gw.service("radio_gateway@lab");
  gw.host("lab");
  gw.state(roach::SERVICE_FAILSAFE);
  gw.last_error("no command received");
  ASSERT_EQ(view.on_service_status(gw, 1'000'000'000).size(), 1u);  // a new state: at once
  roach::SimGroundTruth g;
  g.terrain("turf");
  view.on_ground_truth(g, 1'100'000'000);
  const auto now = parsed(view.latest("roachlab/view/status")->json);
  EXPECT_EQ(now.at("terrain").as_string("t"), "turf");
  const auto& svc = now.at("services").as_array("s").at(0);
  EXPECT_EQ(svc.at("service").as_string("s"), "radio_gateway@lab");
  EXPECT_EQ(svc.at("state").as_string("s"), "failsafe");
  const auto later = view.tick(4'000'000'000);
  ASSERT_EQ(later.size(), 1u);
  EXPECT_EQ(parsed(later[0].json).at("services").as_array("s").at(0).at("state").as_string("s"),
            "silent");
}

}  // namespace
