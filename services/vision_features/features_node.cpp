#include "features_node.hpp"

#include <unistd.h>

#include <algorithm>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>
#include <opencv2/videoio.hpp>
#include <optional>

#include "roachlab/core/log.hpp"
#include "roachlab/core/time.hpp"
#include "roachlab/vision/image_sequence.hpp"

namespace roachlab::vision_features_service {

using Clock = std::chrono::steady_clock;

bool decode_image(const roach::CameraImage& img, cv::Mat& out, std::string& why) {
  const auto& data = img.data();
  if (img.encoding() == roach::IMAGE_JPEG) {
    cv::Mat buf(1, static_cast<int>(data.size()), CV_8U, const_cast<std::uint8_t*>(data.data()));
    out = cv::imdecode(buf, cv::IMREAD_COLOR);
    if (out.empty()) {
      why = "JPEG does not decode";
      return false;
    }
    return true;
  }
  const int channels = img.encoding() == roach::IMAGE_BGR8    ? 3
                       : img.encoding() == roach::IMAGE_MONO8 ? 1
                                                              : 0;
  if (channels == 0) {
    why = "unknown encoding " + std::to_string(static_cast<int>(img.encoding()));
    return false;
  }
  const std::size_t row = static_cast<std::size_t>(img.width()) * channels;
  if (img.width() == 0 || img.height() == 0 || img.step() < row ||
      data.size() < static_cast<std::size_t>(img.step()) * img.height()) {
    why = "size " + std::to_string(img.width()) + "x" + std::to_string(img.height()) + " step " +
          std::to_string(img.step()) + " does not fit " + std::to_string(data.size()) + " bytes";
    return false;
  }
  cv::Mat view(img.height(), img.width(), channels == 3 ? CV_8UC3 : CV_8UC1,
               const_cast<std::uint8_t*>(data.data()), img.step());
  if (channels == 3) {
    out = view.clone();
  } else {
    cv::cvtColor(view, out, cv::COLOR_GRAY2BGR);
  }
  return true;
}

FeaturesNode::FeaturesNode(runtime::ServiceApp& app, dds::Participant& participant,
                           FeaturesSettings config, vision::FeaturePipeline pipeline)
    : app_(app),
      config_(std::move(config)),
      pipeline_(std::move(pipeline)),
      status_(participant, runtime::local_host_name(), static_cast<std::uint32_t>(getpid())),
      writer_(participant.create_writer(dds::topics::kTerrainFeatures)),
      frames_(status_.counter("frames")),
      bad_frames_(status_.counter("bad_frames")),
      skipped_(status_.counter("frames_skipped")) {
  if (config_.source == "dds") {
    reader_ = participant.create_reader(
        dds::topics::kCameraImage,
        [this](const roach::CameraImage& img, const dds::SampleMeta&) { on_image(img); });
  }
}

void FeaturesNode::on_image(const roach::CameraImage& image) {
  if (image.camera_id() != config_.camera_id)
    return;
  {
    std::lock_guard<std::mutex> lock(mutex_);
    if (mailbox_)
      ++skipped_;  // processing is behind: only the newest image matters
    mailbox_ = image;
  }
  wake_.notify_one();
}

void FeaturesNode::process(const cv::Mat& bgr, std::uint32_t frame, std::int64_t capture_ns) {
  const auto t0 = Clock::now();
  std::vector<float> f;
  try {
    pipeline_.features(bgr, f);
  } catch (const std::exception& e) {
    ++bad_frames_;
    status_.set_error(std::string("frame ") + std::to_string(frame) + ": " + e.what());
    return;
  }
  const auto t1 = Clock::now();
  roach::TerrainFeatures msg;
  msg.source_id(config_.camera_id);
  msg.frame_number(frame);
  msg.features(f);
  msg.extractor(pipeline_.label().substr(0, 64));
  msg.capture_time_ns(capture_ns);
  msg.publish_time_ns(wall_now_ns());
  writer_->write(msg);
  ++frames_;
  processing_ms_.push_back(std::chrono::duration<double, std::milli>(t1 - t0).count());
  if (processing_ms_.size() > 100)
    processing_ms_.pop_front();
  frame_times_.push_back(t1);
  while (!frame_times_.empty() && t1 - frame_times_.front() > std::chrono::seconds(2)) {
    frame_times_.pop_front();
  }
}

void FeaturesNode::publish_status() {
  if (!processing_ms_.empty()) {
    std::vector<double> sorted(processing_ms_.begin(), processing_ms_.end());
    std::sort(sorted.begin(), sorted.end());
    status_.set("processing_us_p50", static_cast<std::uint64_t>(sorted[sorted.size() / 2] * 1000));
    status_.set("processing_us_max", static_cast<std::uint64_t>(sorted.back() * 1000));
  }
  if (frame_times_.size() >= 2) {
    const double span =
        std::chrono::duration<double>(frame_times_.back() - frame_times_.front()).count();
    status_.set("frame_rate_mhz",
                static_cast<std::uint64_t>((frame_times_.size() - 1) / span * 1000.0));
  }
  status_.publish();
}

void FeaturesNode::run() {
  status_.set_state(roach::SERVICE_RUNNING);
  auto last_status = Clock::now();
  if (config_.source == "dds") {
    while (!app_.stop_requested()) {
      std::optional<roach::CameraImage> image;
      {
        std::unique_lock<std::mutex> lock(mutex_);
        wake_.wait_for(lock, std::chrono::milliseconds(200),
                       [this] { return mailbox_.has_value() || app_.stop_requested(); });
        image.swap(mailbox_);
      }
      if (image) {
        cv::Mat bgr;
        std::string why;
        if (decode_image(*image, bgr, why)) {
          process(bgr, image->frame_number(), image->capture_time_ns());
        } else {
          ++bad_frames_;
          status_.set_error("bad CameraImage " + std::to_string(image->frame_number()) + ": " +
                            why);
        }
      }
      if (Clock::now() - last_status > std::chrono::seconds(1)) {
        publish_status();
        last_status = Clock::now();
      }
    }
  } else {
    cv::VideoCapture capture;
    const auto colon = config_.source.find(':');
    const std::string kind = config_.source.substr(0, colon);
    const std::string where = colon == std::string::npos ? "" : config_.source.substr(colon + 1);
    const bool index = !where.empty() && std::all_of(where.begin(), where.end(), ::isdigit);
    // images:<printf pattern> is read with cv::imread (vision::ImageSequence), the decoder the
    // normalisation was fitted with; VideoCapture would decode the JPEGs through FFmpeg.
    std::optional<vision::ImageSequence> sequence;
    if (kind == "v4l2") {
      index ? capture.open(std::stoi(where), cv::CAP_V4L2) : capture.open(where, cv::CAP_V4L2);
    } else if (kind == "images") {
      try {
        sequence.emplace(where);
      } catch (const std::exception& e) {
        status_.set_state(roach::SERVICE_ERROR, e.what());
        throw std::runtime_error("cannot open camera source '" + config_.source + "': " + e.what());
      }
    } else {
      capture.open(where, cv::CAP_ANY);  // file:<video>
    }
    if (!sequence && !capture.isOpened()) {
      status_.set_state(roach::SERVICE_ERROR, "cannot open camera source " + config_.source);
      throw std::runtime_error("cannot open camera source '" + config_.source + "'");
    }
    const auto period = std::chrono::duration_cast<Clock::duration>(
        std::chrono::duration<double>(1.0 / config_.rate_hz));
    std::uint32_t frame = 0;
    auto next = Clock::now();
    while (!app_.stop_requested()) {
      cv::Mat bgr;
      bool got = false;
      if (sequence) {
        try {
          got = sequence->next(bgr);
          if (!got) {
            log::info("end of ", config_.source);
            break;
          }
        } catch (const std::exception& e) {  // a corrupt file: counted, skipped
          ++bad_frames_;
          status_.set_error(e.what());
          got = false;
          bgr.release();
        }
      } else {
        got = capture.read(bgr) && !bgr.empty();
      }
      if (sequence && !got) {
        // counted above; the next file follows
      } else if (!got) {
        if (kind == "v4l2") {
          ++bad_frames_;
          status_.set_state(roach::SERVICE_DEGRADED, "camera read failed");
        } else {
          log::info("end of ", config_.source);
          break;
        }
      } else {
        process(bgr, frame++, wall_now_ns());
      }
      if (Clock::now() - last_status > std::chrono::seconds(1)) {
        publish_status();
        last_status = Clock::now();
      }
      next += period;
      app_.sleep_until(next);
    }
  }
  publish_status();
  status_.set_state(roach::SERVICE_STOPPING);
}

}  // namespace roachlab::vision_features_service
