// Real-data results: imports the lab logs, trains the plain model per terrain and jointly, the
// one-hot model and the image-conditioned model (each rollout conditioned on the features of one
// of its terrain's photos, chosen at random by rollout id), holds out 20% of each terrain's
// rollouts, and prints k-step open-loop errors beside the no-change and constant-velocity
// baselines. docs/learning.md ("Real data") quotes its output.
//
//   real_data_eval [--epochs 20] [--seed 1] [--threads 2] [--lab DIR] [--markdown FILE]
#include <chrono>
#include <cstdio>
#include <cstring>
#include <fstream>
#include <map>
#include <opencv2/imgcodecs.hpp>
#include <set>
#include <string>
#include <vector>

#include "bench_tools.hpp"
#include "roachlab/core/splitmix64.hpp"
#include "roachlab/data/data.hpp"
#include "roachlab/data/lab_photos.hpp"
#include "roachlab/learning/learning.hpp"
#include "roachlab/vision/pipeline.hpp"

namespace fs = std::filesystem;
using namespace roachlab;

namespace {

using core::splitmix64;

using test::since;

struct Options {
  int epochs = 20;
  std::uint64_t seed = 1;
  int threads = 2;
  fs::path lab = fs::path(ROACHLAB_SHARED_DIR_DEFAULT) / "data" / "velociroach-lab";
  std::string markdown;
};

learning::TrainResult train_model(learning::DynamicsModel& model, const data::Dataset& train,
                                  data::Conditioning kind, const Options& o,
                                  const std::string& name) {
  const learning::TrainingData td = data::to_training_data(train, kind);
  learning::TrainSettings s;
  s.epochs = o.epochs;
  s.seed = o.seed;
  s.threads = o.threads;
  s.validation_fraction = 0.0;  // the held-out rollouts are evaluated below, never trained on
  s.on_epoch = [&](const learning::EpochReport& r) {
    if (r.epoch == 1 || r.epoch % 5 == 0 || r.epoch == o.epochs)
      std::fprintf(stderr, "  %-18s epoch %3d  train loss %.4f  %.1f s\n", name.c_str(), r.epoch,
                   r.train_loss, r.elapsed_seconds);
  };
  const learning::TrainResult r = learning::train(model, td, s);
  std::fprintf(stderr, "  %-18s %ld samples, %.1f s\n", name.c_str(),
               static_cast<long>(r.train_samples), r.seconds);
  return r;
}

}  // namespace

int main(int argc, char** argv) {
  Options o;
  const test::FlagSetters flags{
      {"--epochs", [&](const std::string& v) { o.epochs = std::stoi(v); }},
      {"--seed", [&](const std::string& v) { o.seed = std::stoull(v); }},
      {"--threads", [&](const std::string& v) { o.threads = std::stoi(v); }},
      {"--lab", [&](const std::string& v) { o.lab = v; }},
      {"--markdown", [&](const std::string& v) { o.markdown = v; }},
  };
  if (!test::parse_flags(argc, argv, flags)) {
    std::fprintf(stderr,
                 "usage: real_data_eval [--epochs N] [--seed S] [--threads T] [--lab DIR] "
                 "[--markdown FILE]\n");
    return 2;
  }
  const auto t_all = std::chrono::steady_clock::now();

  // ---- import ----
  auto t0 = std::chrono::steady_clock::now();
  data::LabImportReport report;
  data::Dataset ds = data::import_lab_logs(o.lab, {}, &report);
  std::printf("import: %zu rows kept of %zu, %zu rollouts, %zu transitions, %.2f s\n", ds.size(),
              report.total().rows, report.total().kept_rollouts, report.total().transitions,
              since(t0));
  const std::vector<std::string> terrains = ds.info.terrain_names;

  // ---- image features: texture extractor + projection, normalisation fitted on the photos ----
  t0 = std::chrono::steady_clock::now();
  vision::FeaturePipeline pipeline(vision::default_config("texture"));
  const auto photos = data::read_lab_photos(o.lab / "images", terrains);
  std::size_t photo_count = 0;
  for (const auto& [label, list] : photos)
    photo_count += list.size();
  data::attach_photo_features(ds, photos, pipeline, o.seed);
  const int feature_dim = pipeline.output_dim();
  std::printf("features: %s, %d values per rollout (%zu photos), %.2f s\n",
              pipeline.label().c_str(), feature_dim, photo_count, since(t0));

  // ---- split: 20% of each terrain's rollouts held out ----
  std::vector<std::int32_t> train_ids, test_ids;
  std::map<int, std::vector<std::int32_t>> test_of_terrain, train_of_terrain;
  for (std::size_t label = 0; label < terrains.size(); ++label) {
    std::vector<std::int64_t> ids;
    for (const auto& r : data::rollout_ranges(ds))
      if (ds.terrain[r.begin] == static_cast<std::int32_t>(label))
        ids.push_back(r.id);
    const learning::RolloutSplit split = learning::split_by_rollout(ids, 0.2, o.seed);
    const std::set<std::int64_t> held(split.validation_rollouts.begin(),
                                      split.validation_rollouts.end());
    for (const std::int64_t id : ids) {
      auto& list = held.count(id) ? test_of_terrain[static_cast<int>(label)]
                                  : train_of_terrain[static_cast<int>(label)];
      list.push_back(static_cast<std::int32_t>(id));
      (held.count(id) ? test_ids : train_ids).push_back(static_cast<std::int32_t>(id));
    }
  }
  const data::Dataset train = data::select_rollouts(ds, train_ids);
  std::printf("split: %zu training rollouts (%zu transitions), %zu held-out rollouts\n",
              train_ids.size(), data::transition_rows(train).size(), test_ids.size());

  // ---- training ----
  std::printf("training: %d epochs, Adam lr 1e-3, batch 1000, %d threads\n", o.epochs, o.threads);
  t0 = std::chrono::steady_clock::now();
  std::vector<std::unique_ptr<learning::PlainModel>> per_terrain;
  for (std::size_t label = 0; label < terrains.size(); ++label) {
    learning::PlainModelSettings ps;
    ps.seed = o.seed + label;
    per_terrain.push_back(std::make_unique<learning::PlainModel>(ps));
    train_model(*per_terrain.back(),
                data::select_rollouts(ds, train_of_terrain[static_cast<int>(label)]),
                data::Conditioning::kNone, o, "plain " + terrains[label]);
  }
  learning::PlainModelSettings ps;
  ps.seed = o.seed;
  learning::PlainModel joint(ps);
  train_model(joint, train, data::Conditioning::kNone, o, "plain joint");
  learning::OneHotModelSettings hs;
  hs.seed = o.seed;
  learning::OneHotConditionedModel one_hot(hs);
  train_model(one_hot, train, data::Conditioning::kOneHot, o, "one-hot joint");
  learning::ImageModelSettings is;
  is.seed = o.seed;
  is.conditioning_dim = feature_dim;
  learning::ImageConditionedModel image(is);
  train_model(image, train, data::Conditioning::kFeatures, o, "image joint");
  const double train_seconds = since(t0);

  // ---- evaluation on the held-out rollouts ----
  t0 = std::chrono::steady_clock::now();
  const learning::Matrix none = data::conditioning_matrix(ds, data::Conditioning::kNone);
  const learning::Matrix hot = data::conditioning_matrix(ds, data::Conditioning::kOneHot);
  const learning::Matrix feat = data::conditioning_matrix(ds, data::Conditioning::kFeatures);
  std::vector<data::StepPredictor> routed;
  for (const auto& m : per_terrain)
    routed.push_back(data::model_predictor(*m, o.threads));
  const data::StepPredictor per_terrain_predictor = data::terrain_routed_predictor(routed);

  auto evaluate_all = [&](const std::vector<std::int32_t>& ids) {
    std::vector<data::Evaluation> ev;
    ev.push_back(data::evaluate("no change", data::no_change_predictor(), ds, none, ids));
    ev.push_back(
        data::evaluate("constant velocity", data::constant_velocity_predictor(0.1), ds, none, ids));
    ev.push_back(data::evaluate("plain per terrain", per_terrain_predictor, ds, hot, ids));
    ev.push_back(
        data::evaluate("plain joint", data::model_predictor(joint, o.threads), ds, none, ids));
    ev.push_back(
        data::evaluate("one-hot joint", data::model_predictor(one_hot, o.threads), ds, hot, ids));
    ev.push_back(
        data::evaluate("image joint", data::model_predictor(image, o.threads), ds, feat, ids));
    return ev;
  };
  std::string md;
  const std::vector<data::Evaluation> all = evaluate_all(test_ids);
  for (int k : {1, 5, 10}) {
    md += "\nAll terrains, " + std::to_string(test_ids.size()) +
          " held-out rollouts, k = " + std::to_string(k) + ":\n\n" + data::evaluation_table(all, k);
  }
  // Verdict: every learned model vs the better baseline, per metric, at k = 1 and 5.
  md += "\nLearned models vs the better of the two baselines (per metric, k = 1 and 5):\n\n";
  bool all_beat = true;
  for (std::size_t m = 2; m < all.size(); ++m) {
    for (int k : {1, 5}) {
      std::string worse;
      for (int q = 0; q < data::kMetricCount; ++q) {
        const double best_baseline = std::min(all[0].at(k).rmse[static_cast<std::size_t>(q)],
                                              all[1].at(k).rmse[static_cast<std::size_t>(q)]);
        if (!(all[m].at(k).rmse[static_cast<std::size_t>(q)] < best_baseline))
          worse += std::string(worse.empty() ? "" : ", ") +
                   data::metric_name(static_cast<data::Metric>(q));
      }
      const double best_nmse = std::min(all[0].at(k).change_nmse, all[1].at(k).change_nmse);
      if (!(all[m].at(k).change_nmse < best_nmse))
        worse += std::string(worse.empty() ? "" : ", ") + "change_nmse";
      all_beat = all_beat && worse.empty();
      md += "* " + all[m].name + ", k = " + std::to_string(k) + ": " +
            (worse.empty() ? std::string("beats both baselines on every metric")
                           : "NOT better than the best baseline on: " + worse) +
            "\n";
    }
  }
  // Per-terrain breakdown (k = 1 and 5).
  for (std::size_t label = 0; label < terrains.size(); ++label) {
    const auto& ids = test_of_terrain[static_cast<int>(label)];
    const std::vector<data::Evaluation> ev = evaluate_all(ids);
    for (int k : {1, 5})
      md += "\n" + terrains[label] + ", " + std::to_string(ids.size()) +
            " held-out rollouts, k = " + std::to_string(k) + ":\n\n" +
            data::evaluation_table(ev, k);
  }
  char tail[256];
  std::snprintf(tail, sizeof tail,
                "\nTraining %.0f s, evaluation %.1f s, total %.0f s. All learned models beat "
                "both baselines at k = 1 and 5 on every metric: %s\n",
                train_seconds, since(t0), since(t_all), all_beat ? "yes" : "no");
  md += tail;
  if (!test::emit_markdown(md, o.markdown)) {
    std::fprintf(stderr, "cannot write %s\n", o.markdown.c_str());
    return 1;
  }
  return 0;
}
