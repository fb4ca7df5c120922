#include "sim_node.hpp"

#include <unistd.h>

#include <cmath>
#include <random>

#include "roachlab/core/log.hpp"
#include "roachlab/core/robot_constants.hpp"
#include "roachlab/core/time.hpp"

namespace roachlab::sim_service {

using Clock = std::chrono::steady_clock;

SimNode::SimNode(runtime::ServiceApp& app, dds::Participant& participant, SimServiceSettings config)
    : app_(app),
      config_(std::move(config)),
      twin_(config_.twin),
      status_(participant, runtime::local_host_name(), static_cast<std::uint32_t>(getpid())) {
  if (config_.camera_rate_hz > 0) {
    camera_ = std::make_unique<twin::TerrainCamera>(config_.twin.sim.arena, config_.camera);
    camera_writer_ = participant.create_writer(dds::topics::kCameraImage);
  }
  if (config_.ground_truth_rate_hz > 0) {
    truth_writer_ = participant.create_writer(dds::topics::kSimGroundTruth);
  }
  control_reader_ = participant.create_reader(
      dds::topics::kSimControl,
      [this](const roach::SimControl& c, const dds::SampleMeta&) { on_control(c); });
}

void SimNode::on_control(const roach::SimControl& c) {
  if (c.robot_id() != config_.robot_id)
    return;
  sim::StartState start{c.start().x(), c.start().y(), c.start().yaw()};
  if (c.random_start()) {
    std::mt19937_64 rng(c.seed() ^ 0x5DEECE66DULL);
    std::uniform_real_distribution<double> r(0.0, 1.0), a(-roachlab::kPi, roachlab::kPi),
        u(0.0, 1.0);
    const double rho = std::sqrt(u(rng)) * 1.0, phi = a(rng);
    start = {rho * std::cos(phi), rho * std::sin(phi), a(rng)};
  }
  twin_.request_reset(c.seed(), start, c.request_id());
  status_.counter("resets") += 1;
  log::info("reset ", c.request_id(), ": seed ", c.seed(), " start (", start.x, ", ", start.y, ", ",
            start.yaw, ")");
}

void SimNode::publish_camera(const twin::TwinSnapshot& snap) {
  const cv::Mat img = camera_->render(snap.truth, (static_cast<std::uint64_t>(snap.run) << 32) ^
                                                      static_cast<std::uint64_t>(frame_));
  image_.camera_id(config_.robot_id);
  image_.frame_number(frame_++);
  image_.width(static_cast<std::uint16_t>(img.cols));
  image_.height(static_cast<std::uint16_t>(img.rows));
  image_.encoding(roach::IMAGE_BGR8);
  image_.step(static_cast<std::uint32_t>(img.step));
  image_.data().assign(img.datastart, img.dataend);
  image_.capture_time_ns(wall_now_ns());
  camera_writer_->write(image_);
}

void SimNode::publish_truth(const twin::TwinSnapshot& snap) {
  const auto& t = snap.truth;
  roach::SimGroundTruth g;
  g.robot_id(config_.robot_id);
  g.run(snap.run);
  g.sim_time_s(t.time);
  roach::Vector3 v;
  v.x(t.position[0]);
  v.y(t.position[1]);
  v.z(t.position[2]);
  g.position_m(v);
  roach::Quaternion q;
  q.w(t.quaternion[0]);
  q.x(t.quaternion[1]);
  q.y(t.quaternion[2]);
  q.z(t.quaternion[3]);
  g.orientation(q);
  v.x(t.velocity_world[0]);
  v.y(t.velocity_world[1]);
  v.z(t.velocity_world[2]);
  g.velocity_m_s(v);
  v.x(t.angular_velocity_body[0]);
  v.y(t.angular_velocity_body[1]);
  v.z(t.angular_velocity_body[2]);
  g.angular_velocity_rad_s(v);
  g.crank_angle_left_rad(t.crank_angle[0]);
  g.crank_angle_right_rad(t.crank_angle[1]);
  g.crank_rate_left_rad_s(t.crank_rate[0]);
  g.crank_rate_right_rad_s(t.crank_rate[1]);
  g.battery_v(static_cast<float>(t.battery_voltage));
  g.terrain(sim::terrain_name(t.terrain));
  g.stamp_ns(wall_now_ns());
  truth_writer_->write(g);
}

void SimNode::publish_status(const twin::TwinSnapshot& snap) {
  status_.set("sim_time_ms", static_cast<std::uint64_t>(snap.truth.time * 1000));
  status_.set("overruns", static_cast<std::uint64_t>(snap.overruns));
  status_.set("radio_commands", snap.radio.commands);
  status_.set("radio_ignored_frames", snap.radio.ignored_frames);
  status_.set("radio_replies_sent", snap.radio.replies_sent);
  status_.set("radio_replies_dropped", snap.radio.replies_dropped);
  status_.set("radio_replies_corrupted", snap.radio.replies_corrupted);
  status_.set("mocap_frames_sent", snap.natnet.frames_sent);
  status_.set("mocap_frames_corrupted", snap.natnet.frames_corrupted);
  status_.set("mocap_frames_untracked", snap.natnet.frames_untracked);
  status_.set("mocap_clients", snap.natnet.clients);
  status_.set("camera_frames", frame_);
  if (snap.truth.diverged)
    status_.set_error("physics diverged; the robot was reset to rest");
  status_.publish();
}

void SimNode::run() {
  twin_.start();
  log::info("robot radio on ", twin_.radio_device(),
            twin_.natnet_command_port() != 0
                ? ", NatNet on port " + std::to_string(twin_.natnet_command_port())
                : std::string(", no NatNet"));
  status_.set_state(roach::SERVICE_RUNNING);
  auto period = [](double hz) {
    return std::chrono::duration_cast<Clock::duration>(std::chrono::duration<double>(1.0 / hz));
  };
  const auto start = Clock::now();
  auto next_camera = start, next_truth = start, next_status = start;
  while (!app_.stop_requested()) {
    const auto now = Clock::now();
    const twin::TwinSnapshot snap = twin_.snapshot();
    if (truth_writer_ && now >= next_truth) {
      publish_truth(snap);
      next_truth += period(config_.ground_truth_rate_hz);
      if (next_truth < now)
        next_truth = now + period(config_.ground_truth_rate_hz);
    }
    if (camera_writer_ && now >= next_camera) {
      publish_camera(snap);
      next_camera += period(config_.camera_rate_hz);
      if (next_camera < now)
        next_camera = now + period(config_.camera_rate_hz);
    }
    if (now >= next_status) {
      publish_status(snap);
      next_status = now + std::chrono::seconds(1);
    }
    Clock::time_point wake = next_status;
    if (truth_writer_)
      wake = std::min(wake, next_truth);
    if (camera_writer_)
      wake = std::min(wake, next_camera);
    app_.sleep_until(wake);
  }
  twin_.stop();
  status_.set_state(roach::SERVICE_STOPPING);
}

}  // namespace roachlab::sim_service
