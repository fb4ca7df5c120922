// sim's adapter: the RealtimeTwin (robot + radio pty + NatNet server, on its own loop thread)
// wired to DDS: CameraImage at the camera rate, SimGroundTruth, ServiceStatus, and SimControl
// resets. The publishing runs on the service's main thread from twin snapshots, so a slow DDS
// write or camera render never delays the physics or the radio.
#pragma once

#include <memory>
#include <mutex>
#include <optional>

#include "roachlab/dds/participant.hpp"
#include "roachlab/dds/status_reporter.hpp"
#include "roachlab/runtime/service_app.hpp"
#include "roachlab/twin/realtime_twin.hpp"
#include "roachlab/twin/terrain_camera.hpp"

namespace roachlab::sim_service {

struct SimServiceSettings {
  twin::TwinSettings twin;
  twin::CameraSettings camera;
  double camera_rate_hz = 10.0;         // 0: no camera
  double ground_truth_rate_hz = 100.0;  // 0: no ground truth
  std::uint16_t robot_id = 1;
};

class SimNode {
 public:
  SimNode(runtime::ServiceApp& app, dds::Participant& participant, SimServiceSettings config);
  void run();

 private:
  void on_control(const roach::SimControl& c);
  void publish_camera(const twin::TwinSnapshot& snap);
  void publish_truth(const twin::TwinSnapshot& snap);
  void publish_status(const twin::TwinSnapshot& snap);

  runtime::ServiceApp& app_;
  SimServiceSettings config_;
  twin::RealtimeTwin twin_;
  std::unique_ptr<twin::TerrainCamera> camera_;
  dds::StatusReporter status_;
  std::unique_ptr<dds::Writer<roach::CameraImage>> camera_writer_;
  std::unique_ptr<dds::Writer<roach::SimGroundTruth>> truth_writer_;
  std::unique_ptr<dds::Reader<roach::SimControl>> control_reader_;
  roach::CameraImage image_;  // reused buffer
  std::uint32_t frame_ = 0;
};

}  // namespace roachlab::sim_service
