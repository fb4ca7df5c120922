// multi_host_model: what the multi-host test needs for an image-conditioned MPC, made in the
// lockstep simulator (`roachlab collect` records no features):
//   DIR/features.cfg  the default texture feature pipeline, fitted on the simulated onboard camera
//                     (the sim service's camera settings) over the arena's terrain; this is what
//                     vision_features runs with on host B (--features-config)
//   DIR/data/         random-policy rollouts (as `roachlab collect`) whose features are those of
//                     the camera image at each rollout's start: train it with
//                     `roachlab train --data DIR/data --model image`
// usage: multi_host_model --out DIR [--rollouts N] [--arena A]. Test tool, not a service.
#include <CLI/CLI.hpp>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <mutex>
#include <random>

#include "roachlab/data/collection.hpp"
#include "roachlab/data/dataset.hpp"
#include "roachlab/twin/terrain_camera.hpp"
#include "roachlab/vision/config.hpp"
#include "roachlab/vision/pipeline.hpp"

int main(int argc, char** argv) {
  CLI::App cli(
      "multi_host_model: fitted texture features + an image-feature dataset from the "
      "lockstep simulator (multi-host test)");
  std::string out;
  std::size_t rollouts = 100;
  std::string terrain = "carpet";
  cli.add_option("--out", out, "Output folder")->required();
  cli.add_option("--rollouts", rollouts, "Rollouts")
      ->check(CLI::Range(2, 100000))
      ->capture_default_str();
  cli.add_option("--terrain", terrain, "carpet, styrofoam, gravel or turf")->capture_default_str();
  CLI11_PARSE(cli, argc, argv);

  try {
    roachlab::sim::Terrain t;
    if (!roachlab::sim::terrain_from_name(terrain, &t))
      throw std::invalid_argument("unknown terrain '" + terrain + "'");
    std::filesystem::create_directories(out);
    roachlab::data::CollectionSettings cs;
    cs.sim.arena = roachlab::sim::ArenaSettings::uniform(t);
    cs.rollouts = rollouts;
    const roachlab::twin::TerrainCamera camera(cs.sim.arena);  // the sim service's defaults

    // Fit the normalisation on views from random poses (the robot's own camera, as on host B).
    roachlab::vision::FeaturePipeline pipeline(roachlab::vision::default_config("texture"));
    std::vector<cv::Mat> views;
    std::mt19937_64 rng(7);
    std::uniform_real_distribution<double> pos(-2.0, 2.0), yaw(-3.14159, 3.14159);
    for (int i = 0; i < 24; ++i) {
      roachlab::sim::GroundTruth g;
      g.position = {pos(rng), pos(rng), 0.03};
      const double h = yaw(rng);
      g.quaternion = {std::cos(h / 2), 0.0, 0.0, std::sin(h / 2)};
      views.push_back(camera.render(g, 1000 + i));
    }
    pipeline.fit_normalisation(views);
    pipeline.save(out + "/features.cfg");

    std::mutex mutex;
    cs.feature_dim = pipeline.output_dim();
    cs.feature_extractor = pipeline.label();
    cs.features = [&](const roachlab::data::RolloutStart& r) {
      const cv::Mat img = camera.render(r.simulator->ground_truth(), 5000 + r.index);
      std::lock_guard<std::mutex> lock(mutex);  // one pipeline: its scratch buffers are shared
      return pipeline.features(img);
    };
    roachlab::data::CollectionReport report;
    const auto ds = roachlab::data::collect(cs, &report);
    roachlab::data::write_dataset(out + "/data", ds);
    std::printf("%s/features.cfg: %s (%d values); %s/data: %zu rollouts in %.1f s\n", out.c_str(),
                pipeline.label().c_str(), pipeline.output_dim(), out.c_str(), report.rollouts,
                report.wall_seconds);
    return 0;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "multi_host_model: error: %s\n", e.what());
    return 1;
  }
}
