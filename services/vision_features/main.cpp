// vision_features: camera -> terrain features (texture or CNN + the paper's random projection)
// -> TerrainFeatures. Run it on the camera's host so that only feature vectors cross the network.
#include <filesystem>
#include <opencv2/imgcodecs.hpp>

#include "features_node.hpp"
#include "roachlab/core/log.hpp"
#include "roachlab/runtime/cli_checks.hpp"

int main(int argc, char** argv) {
  roachlab::runtime::ServiceApp app(
      "vision_features", "vision_features: camera -> terrain features -> TerrainFeatures");
  roachlab::vision_features_service::FeaturesSettings cfg;
  std::string features_config, fit_images;
  auto& cli = app.cli();
  cli.add_option("--source", cfg.source,
                 "Camera: dds (CameraImage topic), v4l2:/dev/videoN or v4l2:N, file:<video>, "
                 "images:<printf pattern, e.g. frames/%04d.jpg>")
      ->capture_default_str();
  cli.add_option("--camera-id", cfg.camera_id, "CameraImage key to follow (= TerrainFeatures id)")
      ->capture_default_str();
  cli.add_option("--rate", cfg.rate_hz, "Capture rate for device and file sources [Hz]")
      ->check(roachlab::cli_checks::Range(0.1, 120.0))
      ->capture_default_str();
  cli.add_option("--features-config", features_config,
                 "Fitted feature pipeline file (docs/vision.md)")
      ->check(CLI::ExistingFile);
  cli.add_option("--fit-images", fit_images,
                 "Instead: fit the default texture pipeline on the images in this folder")
      ->check(CLI::ExistingDirectory);
  if (auto rc = app.parse(argc, argv))
    return *rc;

  return app.run([&] {
    std::optional<roachlab::vision::FeaturePipeline> pipeline;
    if (!features_config.empty()) {
      pipeline.emplace(roachlab::vision::FeaturePipeline::load(features_config));
    } else if (!fit_images.empty()) {
      pipeline.emplace(roachlab::vision::default_config("texture"));
      std::vector<cv::Mat> images;
      std::vector<std::filesystem::path> files;
      for (const auto& e : std::filesystem::directory_iterator(fit_images))
        files.push_back(e.path());
      std::sort(files.begin(), files.end());
      for (const auto& f : files) {
        const auto ext = f.extension().string();
        if (ext != ".jpg" && ext != ".jpeg" && ext != ".png")
          continue;
        cv::Mat img = cv::imread(f.string(), cv::IMREAD_COLOR);
        if (!img.empty())
          images.push_back(img);
      }
      if (images.size() < 2) {
        throw std::invalid_argument("--fit-images " + fit_images + " holds fewer than 2 images");
      }
      pipeline->fit_normalisation(images);
      roachlab::log::info("fitted ", pipeline->label(), " on ", images.size(), " images");
    } else {
      throw std::invalid_argument(
          "give --features-config <fitted file> or --fit-images <folder>: the features' "
          "normalisation must be fitted on images of your terrains (docs/vision.md)");
    }
    if (!pipeline->fitted()) {
      throw std::invalid_argument("--features-config " + features_config +
                                  " has no fitted normalisation (fit it first, docs/vision.md)");
    }
    roachlab::dds::Participant participant(app.participant_config());
    roachlab::vision_features_service::FeaturesNode node(app, participant, cfg,
                                                         std::move(*pipeline));
    node.run();
    return 0;
  });
}
