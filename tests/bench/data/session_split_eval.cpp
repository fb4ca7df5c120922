// Real-data comparison of model options on the split by recording session in time (issue 17):
// each terrain's later sessions are held out (data::split_by_session_time), every option trains a
// joint model on the earlier sessions of all four terrains, and the k-step open-loop errors on
// the held-out sessions are printed per seed and as mean and spread over the seeds, beside the
// no-change and constant-velocity baselines. docs/learning.md ("Model options on the session
// split") quotes its output.
//
//   session_split_eval [--epochs 50] [--seeds 1,2,3] [--threads 2] [--held-out 0.2]
//                      [--variants paper,ms5,...] [--lab DIR] [--markdown FILE]
#include <chrono>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <functional>
#include <map>
#include <sstream>
#include <string>
#include <vector>

#include "bench_tools.hpp"
#include "roachlab/data/data.hpp"
#include "roachlab/learning/learning.hpp"

namespace fs = std::filesystem;
using namespace roachlab;

namespace {

using test::since;

struct Options {
  int epochs = 50;
  std::vector<std::uint64_t> seeds{1, 2, 3};
  int threads = 2;
  double held_out = 0.2;
  std::vector<std::string> variants;
  fs::path lab = fs::path(ROACHLAB_SHARED_DIR_DEFAULT) / "data" / "velociroach-lab";
  std::string markdown;
};

// One model option: what it changes in the plain model's training (the paper's: one-step loss,
// a fixed number of epochs, no validation).
struct Variant {
  std::string name;
  std::string what;
  std::function<void(learning::TrainSettings&, int epochs)> apply;
  learning::Frame frame = learning::Frame::kWorld;
  int members = 1;  // > 1: an ensemble of this many, each with its own seed, predicting the mean
  std::vector<int> hidden{500, 500};
};

std::vector<Variant> all_variants() {
  auto es = [](learning::TrainSettings& t, int epochs) {
    t.validation_fraction = 0.1;  // of the training sessions' rollouts
    t.patience = 8;
    t.keep_best_epoch = true;
    t.epochs = 2 * epochs;
  };
  return {
      {"paper", "plain 2 x 500, one-step loss, fixed epochs (the paper's)",
       [](learning::TrainSettings&, int) {}},
      {"es", "early stopping on 10% of the training rollouts (patience 8, up to 2 x epochs)", es},
      {"ms3", "multi-step loss k = 3",
       [](learning::TrainSettings& t, int) { t.rollout_steps = 3; }},
      {"ms5", "multi-step loss k = 5",
       [](learning::TrainSettings& t, int) { t.rollout_steps = 5; }},
      {"ms10", "multi-step loss k = 10",
       [](learning::TrainSettings& t, int) { t.rollout_steps = 10; }},
      {"ms5es", "multi-step loss k = 5 with early stopping",
       [es](learning::TrainSettings& t, int epochs) {
         es(t, epochs);
         t.rollout_steps = 5;
       }},
      {"ms10es", "multi-step loss k = 10 with early stopping",
       [es](learning::TrainSettings& t, int epochs) {
         es(t, epochs);
         t.rollout_steps = 10;
       }},
      {"hf", "heading frame", [](learning::TrainSettings&, int) {}, learning::Frame::kHeading},
      {"hfes", "heading frame, early stopping", es, learning::Frame::kHeading},
      {"hfms5es", "heading frame, multi-step loss k = 5, early stopping",
       [es](learning::TrainSettings& t, int epochs) {
         es(t, epochs);
         t.rollout_steps = 5;
       },
       learning::Frame::kHeading},
      {"ens5hfms5es", "5-member ensemble (mean) of hfms5es",
       [es](learning::TrainSettings& t, int epochs) {
         es(t, epochs);
         t.rollout_steps = 5;
       },
       learning::Frame::kHeading, 5},
      {"hfms5es_n05", "hfms5es with input noise 0.05 (noise-to-signal)",
       [es](learning::TrainSettings& t, int epochs) {
         es(t, epochs);
         t.rollout_steps = 5;
         t.input_noise = true;
         t.noise_to_signal = 0.05f;
       },
       learning::Frame::kHeading},
      {"hfms5es_n20", "hfms5es with input noise 0.2",
       [es](learning::TrainSettings& t, int epochs) {
         es(t, epochs);
         t.rollout_steps = 5;
         t.input_noise = true;
         t.noise_to_signal = 0.2f;
       },
       learning::Frame::kHeading},
      {"hfms5es_b250", "hfms5es with batches of 250",
       [es](learning::TrainSettings& t, int epochs) {
         es(t, epochs);
         t.rollout_steps = 5;
         t.batch_size = 250;
       },
       learning::Frame::kHeading},
      {"hfms5es_h250",
       "hfms5es with 2 x 250 hidden units",
       [es](learning::TrainSettings& t, int epochs) {
         es(t, epochs);
         t.rollout_steps = 5;
       },
       learning::Frame::kHeading,
       1,
       {250, 250}},
      {"hfms5es_h3",
       "hfms5es with 3 x 500 hidden units",
       [es](learning::TrainSettings& t, int epochs) {
         es(t, epochs);
         t.rollout_steps = 5;
       },
       learning::Frame::kHeading,
       1,
       {500, 500, 500}},
      {"ens5", "5-member ensemble (mean) of the paper's model",
       [](learning::TrainSettings&, int) {}, learning::Frame::kWorld, 5},
      {"hfms10es", "heading frame, multi-step loss k = 10, early stopping",
       [es](learning::TrainSettings& t, int epochs) {
         es(t, epochs);
         t.rollout_steps = 10;
       },
       learning::Frame::kHeading},
  };
}

std::vector<std::string> split_list(const std::string& s) {
  std::vector<std::string> out;
  std::stringstream in(s);
  for (std::string item; std::getline(in, item, ',');)
    if (!item.empty())
      out.push_back(item);
  return out;
}

struct Figures {
  double xy[3] = {0, 0, 0};  // k = 1, 5, 10
  double heading10 = 0;
  double seconds = 0;
  int epochs_run = 0;
};

Figures figures_of(const data::Evaluation& e) {
  Figures f;
  const int ks[3] = {1, 5, 10};
  for (int i = 0; i < 3; ++i)
    f.xy[i] = e.at(ks[i])[data::Metric::kPositionXY];
  f.heading10 = e.at(10)[data::Metric::kHeading];
  return f;
}

std::string mean_sd(const std::vector<double>& v, int digits) {
  double m = 0;
  for (double x : v)
    m += x;
  m /= static_cast<double>(v.size());
  double var = 0;
  for (double x : v)
    var += (x - m) * (x - m);
  const double sd = v.size() > 1 ? std::sqrt(var / static_cast<double>(v.size() - 1)) : 0.0;
  char buf[64];
  std::snprintf(buf, sizeof buf, "%.*f ± %.*f", digits, m, digits, sd);
  return buf;
}

double mean(const std::vector<double>& v) {
  double m = 0;
  for (double x : v)
    m += x;
  return m / static_cast<double>(v.size());
}

int usage() {
  std::fprintf(stderr,
               "usage: session_split_eval [--epochs N] [--seeds 1,2,3] [--threads T] "
               "[--held-out F] [--variants a,b,...] [--lab DIR] [--markdown FILE]\nvariants:");
  for (const Variant& v : all_variants())
    std::fprintf(stderr, "\n  %-8s %s", v.name.c_str(), v.what.c_str());
  std::fprintf(stderr, "\n");
  return 2;
}

}  // namespace

int main(int argc, char** argv) {
  Options o;
  const test::FlagSetters flags{
      {"--epochs", [&](const std::string& v) { o.epochs = std::stoi(v); }},
      {"--seeds",
       [&](const std::string& v) {
         o.seeds.clear();
         for (const std::string& s : split_list(v))
           o.seeds.push_back(std::stoull(s));
       }},
      {"--threads", [&](const std::string& v) { o.threads = std::stoi(v); }},
      {"--held-out", [&](const std::string& v) { o.held_out = std::stod(v); }},
      {"--variants", [&](const std::string& v) { o.variants = split_list(v); }},
      {"--lab", [&](const std::string& v) { o.lab = v; }},
      {"--markdown", [&](const std::string& v) { o.markdown = v; }},
  };
  if (!test::parse_flags(argc, argv, flags))
    return usage();
  if (o.epochs < 1 || o.seeds.empty() || o.threads < 1)
    return usage();
  std::vector<Variant> variants;
  for (const Variant& v : all_variants())
    if (o.variants.empty() ||
        std::find(o.variants.begin(), o.variants.end(), v.name) != o.variants.end())
      variants.push_back(v);
  for (const std::string& name : o.variants) {
    bool known = false;
    for (const Variant& v : all_variants())
      known = known || v.name == name;
    if (!known) {
      std::fprintf(stderr, "unknown variant %s\n", name.c_str());
      return usage();
    }
  }
  const auto t_all = std::chrono::steady_clock::now();
  const data::Dataset ds = data::import_lab_logs(o.lab);
  const data::SessionSplit split = data::split_by_session_time(ds, o.held_out);
  const data::Dataset train = data::select_rollouts(ds, split.train);
  std::printf(
      "session split (held out >= %.0f%% of each terrain's rollouts, latest sessions): "
      "%zu training rollouts in %zu sessions (%zu transitions), %zu held-out rollouts in "
      "%zu sessions:",
      100 * o.held_out, split.train.size(), split.train_sessions.size(),
      data::transition_rows(train).size(), split.test.size(), split.test_sessions.size());
  for (const std::string& s : split.test_sessions)
    std::printf(" %s", s.c_str());
  std::printf("\n");
  const learning::TrainingData td = data::to_training_data(train, data::Conditioning::kNone);
  const learning::Matrix none = data::conditioning_matrix(ds, data::Conditioning::kNone);

  std::string md;
  // baselines (no training, the same starts)
  const data::Evaluation nc =
      data::evaluate("no change", data::no_change_predictor(), ds, none, split.test);
  const data::Evaluation cv = data::evaluate(
      "constant velocity", data::constant_velocity_predictor(0.1), ds, none, split.test);
  std::map<std::string, std::vector<Figures>> results;
  for (const Variant& v : variants) {
    for (std::uint64_t seed : o.seeds) {
      const auto t0 = std::chrono::steady_clock::now();
      std::vector<std::unique_ptr<learning::PlainModel>> members;
      std::vector<data::StepPredictor> predictors;
      learning::TrainResult r;
      for (int m = 0; m < v.members; ++m) {
        // member 0 is the single model of this seed; the others get their own seeds
        const std::uint64_t member_seed = seed + 1000 * static_cast<std::uint64_t>(m);
        learning::PlainModelSettings ps;
        ps.seed = member_seed;
        ps.layout.frame = v.frame;
        ps.hidden = v.hidden;
        members.push_back(std::make_unique<learning::PlainModel>(ps));
        learning::TrainSettings t;
        t.epochs = o.epochs;
        t.seed = member_seed;
        t.threads = o.threads;
        t.validation_fraction = 0.0;
        v.apply(t, o.epochs);
        r = learning::train(*members.back(), td, t);
        if (v.members > 1)
          std::printf(
              "  member %d (seed %llu): %zu epochs, best %d, last validation %.4f, "
              "last train %.4f%s\n",
              m, static_cast<unsigned long long>(member_seed), r.history.size(), r.best_epoch,
              r.history.back().validation_loss, r.history.back().train_loss,
              r.diverged ? " (diverged: best epoch kept)" : "");
        predictors.push_back(data::model_predictor(*members.back(), o.threads));
      }
      const data::StepPredictor mean_of = data::mean_predictor(predictors);
      Figures f = figures_of(data::evaluate(v.name, mean_of, ds, none, split.test));
      f.seconds = since(t0);
      f.epochs_run = static_cast<int>(r.history.size());
      results[v.name].push_back(f);
      std::printf(
          "%-7s seed %llu: xy k=1 %.4f k=5 %.4f k=10 %.4f m, heading k=10 %.4f rad, "
          "%d epochs (best %d), %.0f s\n",
          v.name.c_str(), static_cast<unsigned long long>(seed), f.xy[0], f.xy[1], f.xy[2],
          f.heading10, f.epochs_run, r.best_epoch, f.seconds);
      std::fflush(stdout);
    }
  }
  // table: mean ± sd over seeds, and the change against the paper's model
  char buf[512];
  std::snprintf(buf, sizeof buf,
                "\nHeld-out sessions: %zu rollouts; %d epochs (early stopping: up to %d), seeds",
                split.test.size(), o.epochs, 2 * o.epochs);
  md += buf;
  for (std::uint64_t s : o.seeds)
    md += " " + std::to_string(s);
  md +=
      ". xy position error [m] and heading error [rad], RMS over every k-step chain of the "
      "held-out sessions; mean ± sd over the seeds.\n\n"
      "| model | xy k=1 | xy k=5 | xy k=10 | heading k=10 | xy k=10 vs paper | heading k=10 vs "
      "paper | epochs run | train s |\n|---|---|---|---|---|---|---|---|---|\n";
  for (const data::Evaluation* b : {&nc, &cv}) {
    const Figures f = figures_of(*b);
    std::snprintf(buf, sizeof buf, "| %s | %.4f | %.4f | %.4f | %.4f | | | | |\n", b->name.c_str(),
                  f.xy[0], f.xy[1], f.xy[2], f.heading10);
    md += buf;
  }
  const auto paper = results.find("paper");
  for (const Variant& v : variants) {
    const std::vector<Figures>& fs_ = results[v.name];
    std::vector<double> xy1, xy5, xy10, h10, secs, ep;
    for (const Figures& f : fs_) {
      xy1.push_back(f.xy[0]);
      xy5.push_back(f.xy[1]);
      xy10.push_back(f.xy[2]);
      h10.push_back(f.heading10);
      secs.push_back(f.seconds);
      ep.push_back(f.epochs_run);
    }
    std::string vs_xy, vs_h;
    if (paper != results.end() && v.name != "paper") {
      std::vector<double> pxy, ph;
      for (const Figures& f : paper->second) {
        pxy.push_back(f.xy[2]);
        ph.push_back(f.heading10);
      }
      std::snprintf(buf, sizeof buf, "%+.1f%%", 100.0 * (mean(xy10) / mean(pxy) - 1.0));
      vs_xy = buf;
      std::snprintf(buf, sizeof buf, "%+.1f%%", 100.0 * (mean(h10) / mean(ph) - 1.0));
      vs_h = buf;
    }
    std::snprintf(buf, sizeof buf, "| %s: %s | %s | %s | %s | %s | %s | %s | %.0f | %.0f |\n",
                  v.name.c_str(), v.what.c_str(), mean_sd(xy1, 4).c_str(), mean_sd(xy5, 4).c_str(),
                  mean_sd(xy10, 4).c_str(), mean_sd(h10, 4).c_str(), vs_xy.c_str(), vs_h.c_str(),
                  mean(ep), mean(secs));
    md += buf;
  }
  std::snprintf(buf, sizeof buf, "\nTotal %.0f s.\n", since(t_all));
  md += buf;
  if (!test::emit_markdown(md, o.markdown)) {
    std::fprintf(stderr, "cannot write %s\n", o.markdown.c_str());
    return 1;
  }
  return 0;
}
