#include "learning_verbs.hpp"

#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <memory>
#include <opencv2/imgcodecs.hpp>
#include <optional>
#include <string>
#include <thread>
#include <utility>

#include "planner_options.hpp"
#include "roachlab/data/collection.hpp"
#include "roachlab/data/dataset.hpp"
#include "roachlab/data/evaluation.hpp"
#include "roachlab/data/lab_import.hpp"
#include "roachlab/data/lab_photos.hpp"
#include "roachlab/data/model_kinds.hpp"
#include "roachlab/data/training_data.hpp"
#include "roachlab/learning/ensemble.hpp"
#include "roachlab/learning/frame.hpp"
#include "roachlab/learning/model.hpp"
#include "roachlab/learning/model_io.hpp"
#include "roachlab/learning/training.hpp"
#include "roachlab/planning/baselines.hpp"
#include "roachlab/planning/motion_model.hpp"
#include "roachlab/planning/mpc.hpp"
#include "roachlab/planning/registry.hpp"
#include "roachlab/planning/runner.hpp"
#include "roachlab/plot/plot.hpp"
#include "roachlab/runtime/cli_checks.hpp"
#include "roachlab/runtime/progress.hpp"
#include "roachlab/sim/terrain.hpp"
#include "roachlab/vision/config.hpp"
#include "roachlab/vision/evaluation.hpp"
#include "roachlab/vision/pipeline.hpp"

namespace roachlab::cli {

namespace {

// A loss for the console: "-" when there is none (no validation split), not "nan".
std::string loss_text(double loss) {
  if (!std::isfinite(loss))
    return "-";
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.5f", loss);
  return buf;
}

// Refuses, before any work, an output path that cannot be written: its folder must exist and be
// writable, and an existing file must be writable.
void check_writable(const std::string& path) {
  const std::filesystem::path p(path);
  const std::filesystem::path dir = p.has_parent_path() ? p.parent_path() : ".";
  std::error_code ec;
  if (!std::filesystem::is_directory(dir, ec))
    throw std::invalid_argument("--out " + path + ": folder " + dir.string() + " does not exist");
  if (std::filesystem::is_directory(p, ec))
    throw std::invalid_argument("--out " + path + ": is a folder, expected a file name");
  const bool exists = std::filesystem::exists(p, ec);
  if (::access(exists ? p.c_str() : dir.c_str(), W_OK) != 0)
    throw std::invalid_argument("--out " + path + ": " + (exists ? p : dir).string() +
                                " is not writable");
}

// Wall-clock pacing for `follow --paced`: each act() starts on the next 100 ms boundary, as in
// the live planner's loop (so the CPU idles between steps), and the planning time is the inner
// controller's own.
class PacedController final : public planning::Controller {
 public:
  explicit PacedController(std::unique_ptr<planning::Controller> inner)
      : inner_(std::move(inner)), next_(std::chrono::steady_clock::now()) {}
  const char* name() const override { return inner_->name(); }
  void reset() override { inner_->reset(); }
  using planning::Controller::act;
  void act(const planning::ControlInput& in, planning::ControlOutput& out) override {
    next_ += std::chrono::milliseconds(100);
    std::this_thread::sleep_until(next_);
    const auto t0 = std::chrono::steady_clock::now();
    inner_->act(in, out);
    const double ms =
        std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
    sum_ms_ += ms;
    max_ms_ = std::max(max_ms_, ms);
    ++steps_;
  }
  // The inner controller's planning time (without the pacing sleep) since the last call.
  std::pair<double, double> take_mean_max_ms() {
    const std::pair<double, double> r{steps_ > 0 ? sum_ms_ / steps_ : 0.0, max_ms_};
    sum_ms_ = max_ms_ = 0.0;
    steps_ = 0;
    return r;
  }

 private:
  std::unique_ptr<planning::Controller> inner_;
  std::chrono::steady_clock::time_point next_;
  double sum_ms_ = 0.0, max_ms_ = 0.0;
  int steps_ = 0;
};

}  // namespace

namespace {

sim::Terrain terrain_or_throw(const std::string& name) {
  sim::Terrain t;
  if (!sim::terrain_from_name(name, &t)) {
    throw std::invalid_argument("unknown terrain '" + name + "' (carpet, styrofoam, gravel, turf)");
  }
  return t;
}

}  // namespace

void add_learning_verbs(CLI::App& app, std::vector<Verb>& verbs) {
  // ---------------------------------------------------------------------------- dataset
  {
    auto* group = app.add_subcommand("dataset", "Inspect or repair a dataset folder");
    group->require_subcommand(1);
    auto dir = std::make_shared<std::string>();
    auto* cmd = group->add_subcommand(
        "recover",
        "Repair a dataset folder left by a recorder that crashed or was killed: cut steps.npy "
        "back to its last committed rollout and bring meta.json in line (docs/learning.md)");
    cmd->add_option("dir", *dir, "Dataset folder")->required()->check(CLI::ExistingDirectory);
    verbs.push_back({cmd, [dir] {
                       const data::RecoveryReport r = data::recover_dataset(*dir);
                       const data::Dataset ds = data::load_dataset(*dir);
                       std::printf(
                           "%s: %llu rows in %zu rollouts kept, %llu trailing bytes "
                           "removed, meta.json %s\n",
                           dir->c_str(), static_cast<unsigned long long>(r.rows),
                           data::rollout_ranges(ds).size(),
                           static_cast<unsigned long long>(r.dropped_bytes),
                           r.meta_rewritten ? "rewritten" : "already consistent");
                       return 0;
                     }});
  }
  // ---------------------------------------------------------------------------- collect
  {
    auto o = std::make_shared<data::CollectionSettings>();
    auto terrain = std::make_shared<std::string>("carpet");
    auto out = std::make_shared<std::string>();
    auto* cmd = app.add_subcommand(
        "collect", "Random-policy rollouts in the lockstep simulator -> a dataset folder");
    cmd->add_option("--terrain", *terrain, "carpet, styrofoam, gravel or turf")
        ->capture_default_str();
    cmd->add_option("--rollouts", o->rollouts, "Rollouts")
        ->check(roachlab::cli_checks::Range(1, 100000))
        ->capture_default_str();
    cmd->add_option("--steps", o->steps, "Steps per rollout (0.1 s each)")
        ->check(roachlab::cli_checks::Range(2, 10000))
        ->capture_default_str();
    cmd->add_option("--seed", o->seed, "Seed")->capture_default_str();
    cmd->add_option("--threads", o->threads, "Worker threads")
        ->check(roachlab::cli_checks::Range(1, 64))
        ->capture_default_str();
    cmd->add_option("--command-delay", o->command_delay,
                    "Delay from the state sample to the robot acting on the command [s]; the "
                    "default is the paper's lab's, calibrated (docs/simulator.md)")
        ->check(roachlab::cli_checks::Range(0.0, 0.099))
        ->capture_default_str();
    cmd->add_option("--min-rate", o->policy.min_rev_s, "Lowest setpoint [rev/s]")
        ->capture_default_str();
    cmd->add_option("--max-rate", o->policy.max_rev_s, "Highest setpoint [rev/s]")
        ->capture_default_str();
    cmd->add_option("--out", *out, "Dataset folder to write")->required();
    verbs.push_back({cmd, [o, terrain, out] {
                       o->sim.arena = sim::ArenaSettings::uniform(terrain_or_throw(*terrain));
                       data::CollectionReport report;
                       runtime::Progress progress("collect", o->rollouts);
                       std::size_t finished = 0;
                       o->on_rollout = [&](const data::Dataset&) { progress.update(++finished); };
                       const auto ds = data::collect(*o, &report);
                       o->on_rollout = nullptr;
                       progress.finish();
                       data::write_dataset(*out, ds);
                       std::printf(
                           "%zu rollouts (%zu diverged, dropped), %zu rows, %.1f s "
                           "simulated in %.1f s -> %s\n",
                           report.rollouts, report.diverged_rollouts, ds.size(),
                           report.simulated_seconds, report.wall_seconds, out->c_str());
                       return 0;
                     }});
  }
  // ---------------------------------------------------------------------------- import-lab
  {
    auto folder = std::make_shared<std::string>("../shared/data/velociroach-lab");
    auto out = std::make_shared<std::string>();
    auto* cmd =
        app.add_subcommand("import-lab", "The real VelociRoACH lab logs (CSV) -> a dataset folder");
    cmd->add_option("--logs", *folder, "Folder with carpet.csv, gravel.csv, ...")
        ->check(CLI::ExistingDirectory)
        ->capture_default_str();
    cmd->add_option("--out", *out, "Dataset folder to write")->required();
    auto terrains = std::make_shared<std::vector<std::string>>();
    cmd->add_option("--terrain", *terrains,
                    "Import only this terrain's log (repeat for several; default: all four)")
        ->check(CLI::IsMember(data::LabImportSettings{}.terrains));
    auto force = std::make_shared<bool>(false);
    cmd->add_flag("--force", *force, "Overwrite a data set already in --out");
    auto images = std::make_shared<std::string>();
    cmd->add_option("--images", *images,
                    "Attach terrain features from the lab photos in this folder "
                    "(<terrain>_images_<k>.jpg): each rollout gets one photo of its terrain, so "
                    "the image model trains from the logs");
    auto extractor = std::make_shared<std::string>("texture");
    cmd->add_option("--extractor", *extractor, "Feature extractor for --images (texture, cnn)")
        ->capture_default_str();
    auto pipeline_out = std::make_shared<std::string>();
    cmd->add_option("--pipeline-out", *pipeline_out,
                    "Save the feature pipeline fitted on the photos (for vision_features "
                    "--config)");
    auto photo_seed = std::make_shared<std::uint64_t>(1);
    cmd->add_option("--photo-seed", *photo_seed, "Seed of the photo chosen for each rollout")
        ->capture_default_str();
    verbs.push_back(
        {cmd, [folder, out, terrains, force, images, extractor, pipeline_out, photo_seed] {
           if (images->empty() && !pipeline_out->empty())
             throw std::invalid_argument("--pipeline-out needs --images");
           if (!pipeline_out->empty())
             check_writable(*pipeline_out);
           if (!*force && std::filesystem::exists(std::filesystem::path(*out) / "meta.json"))
             throw std::invalid_argument("--out " + *out +
                                         " already holds a data set: --force to "
                                         "overwrite it");
           data::LabImportSettings options;
           if (!terrains->empty())
             options.terrains = *terrains;
           data::LabImportReport report;
           auto ds = data::import_lab_logs(*folder, options, &report);
           if (!images->empty()) {
             vision::FeaturePipeline pipeline(vision::default_config(*extractor));
             data::attach_photo_features(ds, data::read_lab_photos(*images, ds.info.terrain_names),
                                         pipeline, *photo_seed);
             std::printf("features: %s, %d values per rollout\n", pipeline.label().c_str(),
                         pipeline.output_dim());
             if (!pipeline_out->empty()) {
               pipeline.save(*pipeline_out);
               std::printf("pipeline -> %s\n", pipeline_out->c_str());
             }
           }
           data::write_dataset(*out, ds);
           std::printf("%zu rows from %s -> %s\n", ds.size(), folder->c_str(), out->c_str());
           return 0;
         }});
  }
  // ---------------------------------------------------------------------------- terrain
  {
    auto* group = app.add_subcommand(
        "terrain", "Terrain features from photos: fit and save a vision pipeline, classify photos");
    group->require_subcommand(1);
    auto photos = std::make_shared<std::string>("../shared/data/velociroach-lab/images");
    auto extractor = std::make_shared<std::string>("texture");
    auto out = std::make_shared<std::string>();
    auto* fit = group->add_subcommand(
        "fit",
        "Fit a feature pipeline's normalisation on a folder of terrain photos "
        "(<terrain>_images_<k>.jpg), save it, and print how well its features tell the terrains "
        "apart (leave-one-out nearest centroid and 1-NN)");
    fit->add_option("--photos", *photos, "Photo folder")->capture_default_str();
    fit->add_option("--extractor", *extractor, "texture or cnn")->capture_default_str();
    fit->add_option("--out", *out, "Pipeline file to write (vision_features --config)");
    verbs.push_back(
        {fit, [photos, extractor, out] {
           if (!out->empty())
             check_writable(*out);
           const std::vector<std::string> names = data::default_terrain_names();
           const auto by_label = data::read_lab_photos(*photos, names);
           vision::FeaturePipeline pipeline(vision::default_config(*extractor));
           std::vector<cv::Mat> all;
           std::vector<int> labels;
           for (const auto& [label, list] : by_label)
             for (const cv::Mat& img : list) {
               all.push_back(img);
               labels.push_back(label);
             }
           if (all.size() < 2)
             throw std::invalid_argument("--photos " + *photos + ": fewer than 2 terrain photos");
           pipeline.fit_normalisation(all);
           std::vector<std::vector<float>> f;
           for (const cv::Mat& img : all)
             f.push_back(pipeline.features(img));
           const auto nc = vision::leave_one_out_nearest_centroid(f, labels, names);
           const auto nn = vision::leave_one_out_nearest_neighbour(f, labels, names);
           std::printf("%s: %zu photos, %s, %d values\n", photos->c_str(), all.size(),
                       pipeline.label().c_str(), pipeline.output_dim());
           std::printf("leave-one-out nearest centroid: %d of %d (%.0f%%)\n%s\n", nc.correct(),
                       nc.total(), 100.0 * nc.accuracy(), nc.to_markdown().c_str());
           std::printf("leave-one-out 1-NN: %d of %d (%.0f%%)\n", nn.correct(), nn.total(),
                       100.0 * nn.accuracy());
           std::printf(
               "(the normalisation is fitted on every photo, the held-out one included; "
               "the classes are the photos' own)\n");
           if (!out->empty()) {
             pipeline.save(*out);
             std::printf("pipeline -> %s\n", out->c_str());
           }
           return 0;
         }});
    auto pipe = std::make_shared<std::string>();
    auto refs = std::make_shared<std::string>("../shared/data/velociroach-lab/images");
    auto files = std::make_shared<std::vector<std::string>>();
    auto* classify = group->add_subcommand(
        "classify",
        "Classify photos with a fitted pipeline against reference photos of each terrain: nearest "
        "centroid and nearest photo (1-NN), distances printed");
    classify->add_option("--pipeline", *pipe, "Pipeline file (terrain fit --out)")
        ->required()
        ->check(CLI::ExistingFile);
    classify->add_option("--photos", *refs, "Reference photo folder")->capture_default_str();
    classify->add_option("images", *files, "Photos to classify")
        ->required()
        ->check(CLI::ExistingFile);
    verbs.push_back(
        {classify, [pipe, refs, files] {
           vision::FeaturePipeline pipeline = vision::FeaturePipeline::load(*pipe);
           if (!pipeline.fitted())
             throw std::invalid_argument("--pipeline " + *pipe + " is not fitted");
           const std::vector<std::string> names = data::default_terrain_names();
           std::vector<std::vector<float>> ref;
           std::vector<int> labels;
           for (const auto& [label, list] : data::read_lab_photos(*refs, names))
             for (const cv::Mat& img : list) {
               ref.push_back(pipeline.features(img));
               labels.push_back(label);
             }
           if (ref.empty())
             throw std::invalid_argument("--photos " + *refs + ": no reference photos");
           const auto centroids =
               vision::class_centroids(ref, labels, static_cast<int>(names.size()));
           for (const std::string& file : *files) {
             const cv::Mat img = cv::imread(file, cv::IMREAD_COLOR);
             if (img.empty())
               throw std::runtime_error(file + ": cannot decode the image");
             const std::vector<float> f = pipeline.features(img);
             const int c = vision::nearest_centroid(centroids, f);
             double d_nn = 0;
             const int nn = vision::nearest_row(ref, f, -1, &d_nn);
             std::printf(
                 "%s: nearest centroid %s (distance %.3f), nearest photo %s (%.3f);", file.c_str(),
                 names[static_cast<std::size_t>(c)].c_str(),
                 vision::distance(centroids[static_cast<std::size_t>(c)], f),
                 names[static_cast<std::size_t>(labels[static_cast<std::size_t>(nn)])].c_str(),
                 d_nn);
             for (std::size_t t = 0; t < names.size(); ++t)
               if (!centroids[t].empty())
                 std::printf(" %s %.3f", names[t].c_str(), vision::distance(centroids[t], f));
             std::printf("\n");
           }
           return 0;
         }});
  }
  // ---------------------------------------------------------------------------- train
  {
    auto data_dirs = std::make_shared<std::vector<std::string>>();
    auto kind = std::make_shared<std::string>("plain");
    auto out = std::make_shared<std::string>();
    auto ts = std::make_shared<learning::TrainSettings>();
    auto noise = std::make_shared<bool>(false);
    auto* cmd = app.add_subcommand("train", "Train a dynamics model on dataset folders");
    cmd->add_option("--data", *data_dirs, "Dataset folder (repeat to join several)")
        ->required()
        ->check(CLI::ExistingDirectory);
    cmd->add_option("--model", *kind, "plain, onehot or image")
        ->check(CLI::IsMember(data::model_kind_names()))
        ->capture_default_str();
    cmd->add_option("--out", *out, "Model file to write")->required();
    cmd->add_option("--epochs", ts->epochs, "Epochs")
        ->check(roachlab::cli_checks::Range(1, 10000))
        ->capture_default_str();
    cmd->add_option("--batch", ts->batch_size, "Batch size")
        ->check(roachlab::cli_checks::Range(1, 1000000))
        ->capture_default_str();
    cmd->add_option("--lr", ts->learning_rate, "Adam learning rate")->capture_default_str();
    cmd->add_option("--seed", ts->seed, "Seed (split, shuffling, init)")->capture_default_str();
    cmd->add_option("--threads", ts->threads, "Threads")
        ->check(roachlab::cli_checks::Range(1, 64))
        ->capture_default_str();
    cmd->add_option("--validation", ts->validation_fraction, "Fraction of rollouts held out")
        ->check(roachlab::cli_checks::Range(0.0, 0.9))
        ->capture_default_str();
    cmd->add_flag("--input-noise", *noise, "Gaussian input noise (noise-to-signal 0.01)");
    cmd->add_option("--rollout-steps", ts->rollout_steps,
                    "Multi-step loss over K transitions rolled out open loop (1: the one-step "
                    "loss, the paper's; docs/learning.md)")
        ->check(roachlab::cli_checks::Range(1, 50))
        ->capture_default_str();
    auto frame = std::make_shared<std::string>("world");
    cmd->add_option("--frame", *frame,
                    "world (the paper's) or heading (yaw-invariant inputs and changes)")
        ->check(CLI::IsMember({"world", "heading"}))
        ->capture_default_str();
    cmd->add_option("--patience", ts->patience,
                    "Early stopping: stop after this many epochs without a lower validation loss "
                    "(0: run every epoch; needs --validation > 0)")
        ->check(roachlab::cli_checks::Range(0, 10000))
        ->capture_default_str();
    cmd->add_flag("--keep-best", ts->keep_best_epoch,
                  "Keep the epoch with the lowest validation loss (needs --validation > 0)");
    auto terrain = std::make_shared<std::string>();
    cmd->add_option("--terrain", *terrain,
                    "Train on the rollouts of this terrain only (a name of the data set's "
                    "terrains, e.g. carpet)");
    auto members = std::make_shared<int>(1);
    cmd->add_option("--members", *members,
                    "Train an ensemble of this many members (own initialisation and data order "
                    "each), saved as one ensemble file; 1: a single model")
        ->check(roachlab::cli_checks::Range(1, learning::kMaxMembers))
        ->capture_default_str();
    auto bootstrap = std::make_shared<bool>(false);
    cmd->add_flag("--bootstrap", *bootstrap,
                  "Each ensemble member trains on its own bootstrap resample of the training "
                  "rollouts (PETS); off by default: with 200 rollouts it made the planner worse "
                  "(docs/learning.md)");
    auto weights = std::make_shared<std::string>();
    cmd->add_option("--output-weights", *weights,
                    "Loss weight per output, NAME=W,...: a state name, 'planar' (x, y, vx, vy, "
                    "cos_yaw, sin_yaw, wz) or 'rest'; unnamed outputs weigh 1 (docs/learning.md)");
    verbs.push_back(
        {cmd, [data_dirs, kind, out, ts, noise, weights, frame, terrain, members, bootstrap] {
           if (*bootstrap && *members < 2)
             throw std::invalid_argument("--bootstrap is for ensembles (--members 2 or more)");
           ts->output_weights = data::parse_output_weights(*weights);
           if ((ts->patience > 0 || ts->keep_best_epoch) && !(ts->validation_fraction > 0.0))
             throw std::invalid_argument(
                 "--patience and --keep-best need a validation split (--validation > 0)");
           check_writable(*out);
           // Several --data folders: the library joins them (same features, terrains and
           // period, or a clear error; each folder's rollouts renumbered after the previous).
           std::vector<data::Dataset> parts;
           for (const std::string& dir : *data_dirs)
             parts.push_back(data::load_dataset(dir));
           std::vector<const data::Dataset*> ptrs;
           for (const auto& p : parts)
             ptrs.push_back(&p);
           data::Dataset ds;
           try {
             ds = data::join_datasets(ptrs);
           } catch (const std::invalid_argument& e) {
             throw std::invalid_argument("--data: " + std::string(e.what()) +
                                         " (part k is the k-th --data folder, from 0)");
           }
           if (!terrain->empty()) {
             try {
               ds = data::select_terrain(ds, *terrain);
             } catch (const std::invalid_argument& e) {
               throw std::invalid_argument("--terrain: " + std::string(e.what()));
             }
           }
           const data::ModelKindEntry& entry = data::model_kind(*kind);
           std::vector<std::unique_ptr<learning::DynamicsModel>> made;
           try {
             // Member m is initialised with seed + m; member 0 is the single model.
             for (int m = 0; m < *members; ++m)
               made.push_back(entry.create(
                   ds.info, learning::PlainModelSettings{}.seed + static_cast<std::uint64_t>(m),
                   data::frame_from_name(*frame)));
             if (entry.conditioning == data::Conditioning::kOneHot)
               data::check_terrain_labels(ds);
           } catch (const std::invalid_argument& e) {
             throw std::invalid_argument("--model " + *kind + ": " + e.what());
           }
           learning::Ensemble ensemble(std::move(made));
           const learning::DynamicsModel* model = &ensemble.front();
           const auto td = data::to_training_data(ds, entry.conditioning);
           ts->input_noise = *noise;
           // On a terminal one bar with the losses; in a log one line per epoch.
           auto progress = std::make_shared<runtime::Progress>("train", ts->epochs);
           ts->on_epoch = [total = ts->epochs, progress](const learning::EpochReport& e) {
             char line[160];
             std::snprintf(line, sizeof line, "train %.5f  validation %s  (%.1f s)", e.train_loss,
                           loss_text(e.validation_loss).c_str(), e.elapsed_seconds);
             if (progress->terminal()) {
               progress->update(static_cast<std::size_t>(e.epoch), line);
               return;
             }
             std::printf("epoch %3d/%d  %s\n", e.epoch, total, line);
             std::fflush(stdout);
           };
           if (*members > 1) {
             ts->on_epoch = [epochs = ts->epochs](const learning::EpochReport& e) {
               if (e.epoch == 1 || e.epoch == epochs || e.epoch % 10 == 0)
                 std::printf("member %d epoch %3d/%d  train %.5f  validation %s  (%.1f s)\n",
                             e.member, e.epoch, epochs, e.train_loss,
                             loss_text(e.validation_loss).c_str(), e.elapsed_seconds);
               std::fflush(stdout);
             };
             const auto r = learning::train_ensemble(ensemble, td, *ts, *bootstrap);
             learning::save_ensemble(ensemble, *out);
             for (std::size_t m = 0; m < r.members.size(); ++m)
               std::printf("member %zu: %zu epochs%s, validation %s\n", m,
                           r.members[m].history.size(),
                           r.members[m].stopped_early ? " (stopped early)" : "",
                           loss_text(r.members[m].final_validation_loss()).c_str());
             std::printf(
                 "%s ensemble of %d (%s frame, %d-step loss, %s), %zu validation rollouts, %.1f s "
                 "-> %s\n",
                 kind->c_str(), *members, learning::to_string(model->layout().frame),
                 ts->rollout_steps, *bootstrap ? "bootstrapped" : "no bootstrap",
                 r.validation_rollouts.size(), r.seconds, out->c_str());
             return 0;
           }
           const auto result = learning::train(ensemble.member(0), td, *ts);
           learning::save_ensemble(ensemble, *out);
           std::string how = std::to_string(result.history.size()) + " epochs";
           if (result.stopped_early)
             how += " (stopped early)";
           if (result.restored_best)
             how += ", kept epoch " + std::to_string(result.best_epoch) + " (validation " +
                    loss_text(result.final_validation_loss()) + ")";
           std::printf(
               "%s model (%s frame, %d-step loss), %lld training / %lld validation samples, %s, "
               "%.1f s -> %s\n",
               kind->c_str(), learning::to_string(model->layout().frame), ts->rollout_steps,
               static_cast<long long>(result.train_samples),
               static_cast<long long>(result.validation_samples), how.c_str(), result.seconds,
               out->c_str());
           return 0;
         }});
  }
  // ---------------------------------------------------------------------------- evaluate-model
  {
    auto data_dir = std::make_shared<std::string>();
    auto model_file = std::make_shared<std::string>();
    auto ks = std::make_shared<std::vector<int>>(std::vector<int>{1, 5, 10});
    auto per_terrain = std::make_shared<bool>(false);
    auto json = std::make_shared<std::string>();
    auto* cmd = app.add_subcommand(
        "evaluate-model", "k-step prediction error of a model on a dataset, beside baselines");
    cmd->add_option("--data", *data_dir, "Dataset folder")
        ->required()
        ->check(CLI::ExistingDirectory);
    cmd->add_option("--model", *model_file, "Model file")->required()->check(CLI::ExistingFile);
    cmd->add_option("--k", *ks, "Horizons in steps, comma-separated (each 1-50)")
        ->delimiter(',')
        ->check(roachlab::cli_checks::Range(1, 50))
        ->capture_default_str();
    cmd->add_flag("--per-terrain", *per_terrain,
                  "Also evaluate each terrain's rollouts on their own");
    cmd->add_option("--json", *json,
                    "Also write every figure to this file as JSON (groups: all, then each "
                    "terrain with --per-terrain)");
    verbs.push_back(
        {cmd, [data_dir, model_file, ks, per_terrain, json] {
           if (!json->empty())
             check_writable(*json);
           const auto ds = data::load_dataset(*data_dir);
           const learning::Ensemble ensemble = learning::load_ensemble(*model_file);
           const learning::DynamicsModel* model = &ensemble.front();
           const auto cond = data::conditioning_of(*model);
           if (cond == data::Conditioning::kOneHot)
             data::check_terrain_labels(ds);
           const auto c = data::conditioning_matrix(ds, cond);
           // The model's name: its file name without the folder and the extension.
           const std::string name = std::filesystem::path(*model_file).stem().string();
           data::EvaluationSettings es;
           es.horizons = *ks;
           auto evaluate_on = [&](const std::vector<std::int32_t>& ids) {
             std::vector<data::Evaluation> evs;
             evs.push_back(
                 data::evaluate("no change", data::no_change_predictor(), ds, c, ids, es));
             evs.push_back(data::evaluate("constant velocity", data::constant_velocity_predictor(),
                                          ds, c, ids, es));
             evs.push_back(
                 data::evaluate(name, data::ensemble_predictor(ensemble), ds, c, ids, es));
             return evs;
           };
           std::vector<data::EvaluationGroup> groups;
           groups.push_back({"all", evaluate_on({})});
           if (*per_terrain) {
             for (std::size_t label = 0; label < ds.info.terrain_names.size(); ++label) {
               std::vector<std::int32_t> ids;
               for (const data::RolloutRange& r : data::rollout_ranges(ds))
                 if (ds.terrain[r.begin] == static_cast<std::int32_t>(label))
                   ids.push_back(r.id);
               if (!ids.empty())
                 groups.push_back({ds.info.terrain_names[label], evaluate_on(ids)});
             }
           }
           const std::string members =
               ensemble.size() > 1 ? ", ensemble of " + std::to_string(ensemble.size()) : "";
           std::printf("model %s (%s, %s frame%s) on %s\n", name.c_str(),
                       learning::to_string(model->kind()),
                       learning::to_string(model->layout().frame), members.c_str(),
                       data_dir->c_str());
           for (const auto& g : groups) {
             for (int k : *ks) {
               if (groups.size() > 1)
                 std::printf("%s, ", g.name.c_str());
               std::printf("k = %d\n%s\n", k, data::evaluation_table(g.evaluations, k).c_str());
             }
           }
           if (!json->empty()) {
             std::ofstream out(*json);
             out << data::evaluation_json(groups);
             if (!out.flush())
               throw std::runtime_error("--json " + *json + ": write failed");
             std::printf("figures -> %s\n", json->c_str());
           }
           return 0;
         }});
  }
  // ---------------------------------------------------------------------------- follow
  {
    struct FollowOptions {
      std::string model, path = "straight", waypoints, terrain = "carpet", plot;
      double scale = 1.0, command_delay = 0.025;
      int runs = 1, max_steps = 200;
      std::uint64_t seed = 1;
      bool full_step = false, no_latency = false, stale_telemetry = false, paced = false;
      PlannerOptions planner;
      std::string legacy_controller;
    };
    auto o = std::make_shared<FollowOptions>();
    auto* cmd = app.add_subcommand(
        "follow",
        "Follow a path in the lockstep simulator with a controller of the planner's table "
        "(learned-model MPC: rs, cem, mppi; or diff), print the paper's cost and optionally "
        "plot desired vs executed path");
    o->planner.add_to(*cmd);
    cmd->add_option("--controller", o->legacy_controller,
                    "Deprecated alias: mpc (the default sampling planner) or diff")
        ->check(CLI::IsMember({"mpc", "diff"}));
    cmd->add_option("--model", o->model, "Model file (rs, cem, mppi)");
    cmd->add_option("--path", o->path, "straight, left, right or zigzag")
        ->check(CLI::IsMember({"straight", "left", "right", "zigzag"}))
        ->capture_default_str();
    cmd->add_option("--waypoints", o->waypoints,
                    "Custom path file instead of --path ('x y' per line [m], in the start "
                    "pose's frame; the paper's weights 50, 10, 5)")
        ->check(waypoint_file_check());
    cmd->add_option("--path-scale", o->scale, "Scale the path")->capture_default_str();
    cmd->add_option("--terrain", o->terrain, "Terrain")->capture_default_str();
    cmd->add_option("--runs", o->runs, "Runs (different seeds)")
        ->check(roachlab::cli_checks::Range(1, 1000))
        ->capture_default_str();
    cmd->add_option("--seed", o->seed, "First seed")->capture_default_str();
    cmd->add_option("--max-steps", o->max_steps, "Steps per run at most")->capture_default_str();
    cmd->add_option("--command-delay", o->command_delay,
                    "Each new action takes effect this many seconds after the decision (0 <= s "
                    "< 0.1; the live stack's, mocap frame to radio bytes, is 17-24 ms p50)")
        ->check(roachlab::cli_checks::Range(0.0, 0.099))
        ->capture_default_str();
    cmd->add_flag("--full-step-latency", o->full_step,
                  "Instead: each action takes effect one whole step (100 ms) after the decision, "
                  "as over a radio that answers once per command");
    cmd->add_flag("--no-latency", o->no_latency, "Apply each action at once (no delay at all)");
    cmd->add_flag("--telemetry-from-last-command", o->stale_telemetry,
                  "Telemetry in the state is the reply to the previous command (~0.1 s old), as "
                  "from a radio gateway exchanging once per command");
    cmd->add_flag("--paced", o->paced,
                  "Plan at most every 100 ms of wall time, as the live loop (planning times as "
                  "the live planner sees them; the run takes real time)");
    cmd->add_option("--plot", o->plot, "Write the first run's paths as a PNG");
    verbs.push_back(
        {cmd, [o] {
           if (o->legacy_controller == "diff")
             o->planner.set_planner("diff");
           else if (o->legacy_controller == "mpc" &&
                    !planning::is_sampling_planner(o->planner.planner()))
             o->planner.set_planner(planning::kDefaultPlanner);
           const std::string name = o->planner.planner();
           if (name == "explore" || name == "stop")
             throw std::invalid_argument("follow needs a path-following controller (" +
                                         std::string("rs, cem, mppi or diff), not '") + name + "'");
           const auto kind = *planning::path_kind_from_name(o->path);
           std::optional<learning::Ensemble> ensemble;  // a model file: an ensemble of one
           planning::ControllerSettings cc = o->planner.config();
           if (planning::controller_entry(name).needs_model) {
             if (o->model.empty())
               throw std::invalid_argument("--planner " + name + " needs --model <file>");
             ensemble.emplace(learning::load_ensemble(o->model));
             if (ensemble->front().conditioning_dim() != 0) {
               throw std::invalid_argument(
                   "follow runs plain models (conditioned ones: the planner service)");
             }
             cc.ensemble = &*ensemble;
             std::printf("%s%s\n", PlannerOptions::describe(name, cc.mpc).c_str(),
                         ensemble->size() > 1
                             ? (", ensemble of " + std::to_string(ensemble->size()) + " (" +
                                planning::ensemble_mode_name(cc.ensemble_mode) + ")")
                                   .c_str()
                             : "");
           }
           std::vector<planning::Point2> custom;
           if (!o->waypoints.empty())
             custom = planning::read_waypoints(o->waypoints);
           const std::string path_name = o->waypoints.empty() ? o->path : o->waypoints;
           double sum = 0, sum2 = 0;
           int finished = 0;
           for (int r = 0; r < o->runs; ++r) {
             sim::SimSettings sc;
             sc.arena = sim::ArenaSettings::uniform(terrain_or_throw(o->terrain));
             sim::Simulator simulator(sc);
             planning::RunSettings rs;
             rs.sim_seed = o->seed + static_cast<std::uint64_t>(r);
             rs.max_steps = o->max_steps;
             rs.command_latency = o->full_step && !o->no_latency;
             rs.command_delay = o->no_latency ? 0.0 : o->command_delay;
             rs.telemetry_from_last_command = o->stale_telemetry;
             const planning::Pose2 start{rs.start.x, rs.start.y, rs.start.yaw};
             planning::Task task;
             if (custom.empty()) {
               task = planning::make_task(kind, start, o->scale);
             } else {
               task.path = planning::path_relative_to(custom, start, o->scale);
               task.weights = planning::default_weights(planning::PathKind::kCustom);
             }
             cc.mpc.seed = rs.sim_seed;
             std::unique_ptr<planning::Controller> controller = planning::make_controller(name, cc);
             PacedController* paced = nullptr;
             if (o->paced) {
               auto p = std::make_unique<PacedController>(std::move(controller));
               paced = p.get();
               controller = std::move(p);
             }
             const auto res = planning::run_closed_loop(simulator, *controller, task, rs);
             const double c = res.cost.mean();
             sum += c;
             sum2 += c * c;
             finished += res.finished ? 1 : 0;
             double plan_ms = 0, plan_max_ms = 0;
             for (double p : res.planning_seconds) {
               plan_ms += p * 1e3;
               plan_max_ms = std::max(plan_max_ms, p * 1e3);
             }
             if (paced != nullptr) {
               const auto [mean_ms, max_ms] = paced->take_mean_max_ms();
               plan_ms = mean_ms * res.steps;
               plan_max_ms = max_ms;
             }
             std::printf(
                 "run %d: cost %.3f per point, %d steps, %s, planning %.2f ms "
                 "mean, %.2f ms max\n",
                 r + 1, c, res.steps, res.finished ? "finished" : "not finished",
                 res.steps > 0 ? plan_ms / res.steps : 0.0, plan_max_ms);
             if (r == 0 && !o->plot.empty()) {
               plot::plot_paths(task.path, {{res.trajectory, ""}}, o->plot,
                                name + " on " + o->terrain + ", " + path_name + " path: cost " +
                                    std::to_string(c));
               std::printf("plot: %s\n", o->plot.c_str());
             }
           }
           const double mean = sum / o->runs;
           const double sd = std::sqrt(std::max(0.0, sum2 / o->runs - mean * mean));
           std::printf(
               "%s, %s path on %s: cost %.3f +/- %.3f over %d runs (%d "
               "finished)\n",
               name.c_str(), path_name.c_str(), o->terrain.c_str(), mean, sd, o->runs, finished);
           return 0;
         }});
  }
}

}  // namespace roachlab::cli
