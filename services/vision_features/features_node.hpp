// vision_features' adapter: camera frames (the CameraImage topic, a V4L2 device, a video file or
// an image sequence) -> the vision FeaturePipeline -> TerrainFeatures, with frame rate and
// processing time in ServiceStatus. Images need not leave this host: only the small feature
// vector crosses the network.
//
// Threads: the DDS listener only copies the newest CameraImage into a one-slot mailbox; the
// processing thread (run()) owns the pipeline and the capture device and is the only writer.
#pragma once

#include <condition_variable>
#include <deque>
#include <memory>
#include <mutex>
#include <opencv2/core.hpp>
#include <optional>
#include <string>

#include "roachlab/dds/participant.hpp"
#include "roachlab/dds/status_reporter.hpp"
#include "roachlab/runtime/service_app.hpp"
#include "roachlab/vision/pipeline.hpp"

namespace roachlab::vision_features_service {

struct FeaturesSettings {
  std::string source = "dds";   // dds | v4l2:<device or index> | file:<path> | images:<pattern>
  std::uint16_t camera_id = 1;  // CameraImage key to follow; TerrainFeatures.source_id
  double rate_hz = 10.0;        // capture rate for device/file sources (dds follows the topic)
};

// Decodes a CameraImage into a BGR cv::Mat; false (with the reason) for a malformed image.
bool decode_image(const roach::CameraImage& image, cv::Mat& out, std::string& why);

class FeaturesNode {
 public:
  FeaturesNode(runtime::ServiceApp& app, dds::Participant& participant, FeaturesSettings config,
               vision::FeaturePipeline pipeline);
  void run();

 private:
  void on_image(const roach::CameraImage& image);
  void process(const cv::Mat& bgr, std::uint32_t frame, std::int64_t capture_ns);
  void publish_status();

  runtime::ServiceApp& app_;
  FeaturesSettings config_;
  vision::FeaturePipeline pipeline_;
  dds::StatusReporter status_;
  std::unique_ptr<dds::Writer<roach::TerrainFeatures>> writer_;
  std::unique_ptr<dds::Reader<roach::CameraImage>> reader_;

  std::mutex mutex_;
  std::condition_variable wake_;
  std::optional<roach::CameraImage> mailbox_;  // newest image not yet processed

  std::deque<double> processing_ms_;
  std::deque<std::chrono::steady_clock::time_point> frame_times_;
  std::atomic<std::uint64_t>& frames_;
  std::atomic<std::uint64_t>& bad_frames_;
  std::atomic<std::uint64_t>& skipped_;
};

}  // namespace roachlab::vision_features_service
