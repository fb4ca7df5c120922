// Every IDL type survives CDR serialisation with every field set to a non-default value, its
// serialised size stays within the type's declared maximum, and keyed types hash their keys.
#include <fastdds/rtps/common/SerializedPayload.h>
#include <gtest/gtest.h>

#include <cstdint>
#include <string>

#include "roachlab/dds/topics.hpp"

namespace {

template <class T>
T roundtrip(const T& in, std::uint32_t* serialized_size = nullptr) {
  typename roachlab::dds::PubSubTypeOf<T>::type type;
  eprosima::fastrtps::rtps::SerializedPayload_t payload(type.m_typeSize);
  EXPECT_TRUE(type.serialize(const_cast<T*>(&in), &payload));
  EXPECT_LE(payload.length, type.m_typeSize);
  if (serialized_size != nullptr)
    *serialized_size = payload.length;
  T out;
  EXPECT_TRUE(type.deserialize(&payload, &out));
  return out;
}

template <class T>
eprosima::fastrtps::rtps::InstanceHandle_t key_of(const T& sample) {
  typename roachlab::dds::PubSubTypeOf<T>::type type;
  eprosima::fastrtps::rtps::InstanceHandle_t handle;
  EXPECT_TRUE(type.m_isGetKeyDefined);
  EXPECT_TRUE(type.getKey(const_cast<T*>(&sample), &handle, false));
  return handle;
}

roach::Vector3 vec(double x, double y, double z) {
  roach::Vector3 v;
  v.x(x);
  v.y(y);
  v.z(z);
  return v;
}

TEST(CdrRoundTrip, MotorCommand) {
  roach::MotorCommand c;
  c.robot_id(0xBEEF);
  c.sequence_number(4000000001u);
  c.issue_time_ns(1765600000123456789LL);
  c.expiry_time_ns(1765600000323456789LL);
  c.mode(roach::DRIVE_PWM);
  c.left_rate_hz(7.25f);
  c.right_rate_hz(-3.5f);
  c.left_pwm(0.5f);
  c.right_pwm(-0.95f);
  c.source("planner@lab-c");
  EXPECT_EQ(roundtrip(c), c);
  roach::MotorCommand other = c;
  other.robot_id(2);
  EXPECT_NE(key_of(c), key_of(other));
  other = c;
  other.left_rate_hz(1.0f);  // not a key field: same instance
  EXPECT_EQ(key_of(c), key_of(other));
}

TEST(CdrRoundTrip, RobotTelemetry) {
  roach::RobotTelemetry t;
  t.robot_id(1);
  t.sample_index(123456);
  t.robot_time_us(4294967000u);
  t.command_send_time_ns(111);
  t.gateway_receive_time_ns(222);
  t.crank_angle_left_rad(1234.5);
  t.crank_angle_right_rad(-17.25);
  t.crank_rate_left_rad_s(40.5);
  t.crank_rate_right_rad_s(39.0);
  t.commanded_angle_left_rad(1235.0);
  t.commanded_angle_right_rad(-17.0);
  t.pwm_left(0.75f);
  t.pwm_right(-0.25f);
  t.gyro_rad_s(vec(0.1, -0.2, 1.5));
  t.accel_m_s2(vec(0.3, 0.1, 9.81));
  t.bemf_left_v(1.25f);
  t.bemf_right_v(-1.5f);
  t.battery_v(3.9f);
  t.raw_pos_left(-2000000000);
  t.raw_pos_right(2000000000);
  t.raw_compos_left(-5);
  t.raw_compos_right(7);
  t.raw_duty_left(3800);
  t.raw_duty_right(-3800);
  t.raw_gyro_x(-32768);
  t.raw_gyro_y(32767);
  t.raw_gyro_z(1234);
  t.raw_accel_x(-4096);
  t.raw_accel_y(100);
  t.raw_accel_z(4096);
  t.raw_bemf_left(512);
  t.raw_bemf_right(-512);
  t.raw_vbatt(900);
  t.rssi_dbm(-67);
  EXPECT_EQ(roundtrip(t), t);
}

TEST(CdrRoundTrip, RigidBodyPose) {
  roach::RigidBodyPose p;
  p.body_id(7);
  p.name("velociroach");
  p.frame_number(162734);
  p.frame(roach::FRAME_MOCAP_Y_UP);
  p.position_m(vec(0.1744466, 1.4471314, -0.734304));
  roach::Quaternion q;
  q.x(-0.05459423);
  q.y(0.5099482);
  q.z(0.04370357);
  q.w(-0.8573577);
  p.orientation(q);
  p.mean_marker_error_m(0.0005152203f);
  p.tracking_valid(true);
  p.system_latency_s(0.005495f);
  p.camera_mid_exposure_time_ns(99);
  p.receive_time_ns(100);
  EXPECT_EQ(roundtrip(p), p);
}

TEST(CdrRoundTrip, CameraImageLarge) {
  roach::CameraImage img;
  img.camera_id(1);
  img.frame_number(42);
  img.width(227);
  img.height(227);
  img.encoding(roach::IMAGE_BGR8);
  img.step(227 * 3);
  std::vector<std::uint8_t> data(227u * 227u * 3u);
  for (size_t i = 0; i < data.size(); ++i)
    data[i] = static_cast<std::uint8_t>(i * 31u + 7u);
  img.data(data);
  img.capture_time_ns(-1);
  std::uint32_t size = 0;
  EXPECT_EQ(roundtrip(img, &size), img);
  EXPECT_GT(size, data.size());
}

TEST(CdrRoundTrip, TerrainFeatures) {
  roach::TerrainFeatures f;
  f.source_id(3);
  f.frame_number(9);
  f.features({0.5f, -1.25f, 2.0f, 0.0f, -0.125f, 1.0f});
  f.extractor("texture/1+proj5");
  f.capture_time_ns(5);
  f.publish_time_ns(6);
  EXPECT_EQ(roundtrip(f), f);
}

TEST(CdrRoundTrip, PathSpec) {
  roach::PathSpec p;
  p.robot_id(1);
  p.revision(3);
  p.name("zigzag");
  p.relative_to_start(true);
  std::vector<roach::Point2> pts;
  for (int i = 0; i < 5; ++i) {
    roach::Point2 pt;
    pt.x(i);
    pt.y(i % 2);
    pts.push_back(pt);
  }
  p.waypoints(pts);
  roach::CostWeights w;
  w.perpendicular(60.f);
  w.forward(10.f);
  w.heading(5.f);
  p.weights(w);
  EXPECT_EQ(roundtrip(p), p);
}

TEST(CdrRoundTrip, PlannerStatus) {
  roach::PlannerStatus s;
  s.robot_id(1);
  s.mode(roach::PLANNER_MPC);
  s.step(77);
  s.active(false);
  s.stop_reason("pose older than 200 ms");
  for (int i = 0; i < 5; ++i) {
    roach::ActionPair a;
    a.left_rate_hz(2.f + i);
    a.right_rate_hz(9.f - i);
    s.best_actions().push_back(a);
    roach::Pose2 p;
    p.x(0.1 * i);
    p.y(-0.05 * i);
    p.yaw(0.01 * i);
    s.predicted_trajectory().push_back(p);
  }
  roach::CostTerms c;
  c.total(12.5f);
  c.perpendicular(0.1f);
  c.forward(-0.4f);
  c.heading(0.2f);
  s.predicted_cost(c);
  s.path_segment(2);
  s.planning_time_s(0.0025f);
  s.candidates(400);
  s.pose_age_s(0.006f);
  s.telemetry_age_s(0.04f);
  s.features_age_s(-1.f);
  s.stamp_ns(123);
  EXPECT_EQ(roundtrip(s), s);
}

TEST(CdrRoundTrip, ServiceStatus) {
  roach::ServiceStatus s;
  s.service("radio_gateway@lab-a");
  s.host("lab-a");
  s.pid(4242);
  s.state(roach::SERVICE_FAILSAFE);
  for (int i = 0; i < 3; ++i) {
    roach::Counter c;
    c.name("counter_" + std::to_string(i));
    c.value(1000000000000ULL + static_cast<unsigned long long>(i));
    s.counters().push_back(c);
  }
  s.last_error("no command for 250 ms: motors stopped");
  s.stamp_ns(1);
  EXPECT_EQ(roundtrip(s), s);
  roach::ServiceStatus other = s;
  other.service("mocap@lab-a");
  EXPECT_NE(key_of(s), key_of(other));
}

TEST(CdrRoundTrip, SimGroundTruthAndSimControl) {
  roach::SimGroundTruth g;
  g.robot_id(1);
  g.run(4);
  g.sim_time_s(12.345);
  g.position_m(vec(0.5, -0.25, 0.03));
  roach::Quaternion q;
  q.x(0.1);
  q.y(0.2);
  q.z(0.3);
  q.w(0.927);
  g.orientation(q);
  g.velocity_m_s(vec(0.2, 0.01, 0.0));
  g.angular_velocity_rad_s(vec(0.0, 0.1, 1.2));
  g.crank_angle_left_rad(300.5);
  g.crank_angle_right_rad(299.0);
  g.crank_rate_left_rad_s(37.7);
  g.crank_rate_right_rad_s(36.1);
  g.battery_v(3.95f);
  g.terrain("styrofoam");
  g.stamp_ns(77);
  EXPECT_EQ(roundtrip(g), g);

  roach::SimControl c;
  c.robot_id(1);
  c.request_id(9);
  c.seed(0xFFFFFFFFFFULL);
  c.random_start(false);
  roach::Pose2 p;
  p.x(0.1);
  p.y(-0.2);
  p.yaw(3.0);
  c.start(p);
  EXPECT_EQ(roundtrip(c), c);
}

template <class T>
std::string registered_name() {
  typename roachlab::dds::PubSubTypeOf<T>::type type;
  return type.getName();
}

TEST(Topics, TableMatchesTheGeneratedTypesAndRoles) {
  namespace tp = roachlab::dds::topics;
  const auto& all = roachlab::dds::kAllTopics;
  EXPECT_EQ(all[0].type, registered_name<roach::MotorCommand>());
  EXPECT_EQ(all[1].type, registered_name<roach::RobotTelemetry>());
  EXPECT_EQ(all[2].type, registered_name<roach::RigidBodyPose>());
  EXPECT_EQ(all[3].type, registered_name<roach::CameraImage>());
  EXPECT_EQ(all[4].type, registered_name<roach::TerrainFeatures>());
  EXPECT_EQ(all[5].type, registered_name<roach::PathSpec>());
  EXPECT_EQ(all[6].type, registered_name<roach::PlannerStatus>());
  EXPECT_EQ(all[7].type, registered_name<roach::ServiceStatus>());
  EXPECT_EQ(all[8].type, registered_name<roach::SimGroundTruth>());
  EXPECT_EQ(all[9].type, registered_name<roach::SimControl>());
  EXPECT_EQ(all[0].name, tp::kMotorCommand.name);
  for (const auto& t : all) {
    bool role_declared = false;
    for (auto role : roachlab::dds::kQosRoles)
      role_declared |= (role == t.role);
    EXPECT_TRUE(role_declared) << t.name << " uses undeclared role " << t.role;
  }
}

}  // namespace
