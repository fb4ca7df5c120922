// Training benchmark: the plain model (23 -> 500 -> 500 -> 24) on 10,000 synthetic samples
// (200 rollouts x 50 steps of the toy roach dynamics in tests/unit/learning), 50 epochs,
// batch 1000, Adam 1e-3, validation = 10% of the rollouts. Prints wall time and losses.
//
//   learning_train_bench [--threads N] [--epochs E] [--rollouts R] [--export DIR]
//                        [--rollout-steps K] [--members M]
//
// --rollout-steps K trains with the multi-step loss over K transitions; --members M trains M
// models one after the other (own initialisation and data order: the cost of an M-member
// ensemble) and prints the total.
//
// --export DIR writes what torch_reference.py needs to train the IDENTICAL network on the
// IDENTICAL data from the IDENTICAL initial weights in the IDENTICAL batch order (.npy files):
//   x_train (23 x Ntr), y_train (24 x Ntr), x_val, y_val  normalised inputs / targets
//   w0 b0 w1 b1 w2 b2                                     initial weights (out x in), biases
//   order (epochs x Ntr, int64)                           sample order of every epoch
//   settings.txt                                          lr, betas, eps, batch, epochs
#include <chrono>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <string>

#include "roachlab/learning/learning.hpp"
#include "synthetic_dynamics.hpp"

namespace {

using namespace roachlab::learning;

void write_npy(const std::filesystem::path& path, const std::string& descr, bool fortran,
               const std::string& shape, const void* data, std::size_t bytes) {
  std::string header = "{'descr': '" + descr +
                       "', 'fortran_order': " + (fortran ? "True" : "False") +
                       ", 'shape': " + shape + ", }";
  const std::size_t unpadded = 10 + header.size() + 1;
  header.append((64 - unpadded % 64) % 64, ' ');
  header.push_back('\n');
  std::ofstream f(path, std::ios::binary);
  const char magic[] = "\x93NUMPY\x01\x00";
  f.write(magic, 8);
  const std::uint16_t len = static_cast<std::uint16_t>(header.size());
  const char len_bytes[2] = {static_cast<char>(len & 0xFF), static_cast<char>(len >> 8)};
  f.write(len_bytes, 2);
  f.write(header.data(), static_cast<std::streamsize>(header.size()));
  f.write(static_cast<const char*>(data), static_cast<std::streamsize>(bytes));
  if (!f)
    throw std::runtime_error("cannot write " + path.string());
}

void write_matrix(const std::filesystem::path& path, const Matrix& m) {
  write_npy(path, "<f4", true,
            "(" + std::to_string(m.rows()) + ", " + std::to_string(m.cols()) + ")", m.data(),
            static_cast<std::size_t>(m.size()) * sizeof(float));
}

std::string load_average() {
  std::ifstream f("/proc/loadavg");
  std::string a, b, c;
  f >> a >> b >> c;
  return a + " " + b + " " + c;
}

Matrix gather_cols(const Matrix& m, const std::vector<Eigen::Index>& idx) {
  Matrix out(m.rows(), static_cast<Eigen::Index>(idx.size()));
  for (std::size_t i = 0; i < idx.size(); ++i)
    out.col(static_cast<Eigen::Index>(i)) = m.col(idx[i]);
  return out;
}

}  // namespace

int main(int argc, char** argv) {
  int threads = 2, epochs = 50, rollouts = 200, rollout_steps = 1, members = 1;
  std::string export_dir;
  for (int i = 1; i < argc; ++i) {
    const std::string a = argv[i];
    auto value = [&]() -> std::string {
      if (i + 1 >= argc) {
        std::cerr << a << " needs a value\n";
        std::exit(2);
      }
      return argv[++i];
    };
    if (a == "--threads") {
      threads = std::stoi(value());
    } else if (a == "--epochs") {
      epochs = std::stoi(value());
    } else if (a == "--rollouts") {
      rollouts = std::stoi(value());
    } else if (a == "--export") {
      export_dir = value();
    } else if (a == "--rollout-steps") {
      rollout_steps = std::stoi(value());
    } else if (a == "--members") {
      members = std::stoi(value());
    } else {
      std::cerr << "usage: learning_train_bench [--threads N] [--epochs E] [--rollouts R] "
                   "[--export DIR] [--rollout-steps K] [--members M]\n";
      return 2;
    }
  }

  roachlab::learning::test::SyntheticSettings opt;
  opt.rollouts = rollouts;
  opt.noise = 0.002;
  const TrainingData data = roachlab::learning::test::make_synthetic_data(opt);

  TrainSettings ts;  // defaults: Adam 1e-3 / 0.9 / 0.999 / 1e-8, batch 1000, 50 epochs
  ts.epochs = epochs;
  ts.threads = threads;
  ts.seed = 1;
  ts.fit_normalization = false;  // fitted below, identically to train(), so it can be exported

  PlainModel model;  // default architecture and seed
  const RolloutSplit split = split_by_rollout(data.rollout_ids, ts.validation_fraction, ts.seed);
  {
    Matrix x_raw(model.input_dim(), data.size());
    x_raw.topRows(21) = data.states.bottomRows(21);
    x_raw.bottomRows(2) = data.actions;
    model.set_normalizers(Normalizer::fit(gather_cols(x_raw, split.train)),
                          Normalizer::fit(gather_cols(data.deltas, split.train)));
  }

  if (!export_dir.empty()) {
    const std::filesystem::path dir(export_dir);
    std::filesystem::create_directories(dir);
    Matrix x(model.input_dim(), data.size());
    model.normalize_input(data.states, data.actions, x);
    Matrix y(model.output_dim(), data.size());
    model.output_normalizer().normalize(data.deltas, y);
    write_matrix(dir / "x_train.npy", gather_cols(x, split.train));
    write_matrix(dir / "y_train.npy", gather_cols(y, split.train));
    write_matrix(dir / "x_val.npy", gather_cols(x, split.validation));
    write_matrix(dir / "y_val.npy", gather_cols(y, split.validation));
    for (std::size_t l = 0; l < model.layers().size(); ++l) {
      write_matrix(dir / ("w" + std::to_string(l) + ".npy"), model.layers()[l].weight);
      write_matrix(dir / ("b" + std::to_string(l) + ".npy"), model.layers()[l].bias);
    }
    const auto n_tr = static_cast<Eigen::Index>(split.train.size());
    std::vector<std::int64_t> order;
    for (int e = 1; e <= epochs; ++e) {
      for (auto i : epoch_order(ts.seed, e, n_tr))
        order.push_back(i);
    }
    write_npy(dir / "order.npy", "<i8", false,
              "(" + std::to_string(epochs) + ", " + std::to_string(n_tr) + ")", order.data(),
              order.size() * sizeof(std::int64_t));
    std::ofstream s(dir / "settings.txt");
    s << "lr " << ts.learning_rate << "\nbeta1 " << ts.beta1 << "\nbeta2 " << ts.beta2 << "\neps "
      << ts.epsilon << "\nbatch " << ts.batch_size << "\nepochs " << epochs << "\n";
    std::cout << "exported data set, initial weights and batch order to " << dir << "\n";
  }

  std::cout << "load average before: " << load_average() << "\n";
  ts.on_epoch = [](const EpochReport& r) {
    if (r.epoch == 1 || r.epoch % 10 == 0) {
      std::printf("epoch %3d  train %.6f  val %.6f  %.2f s\n", r.epoch, r.train_loss,
                  r.validation_loss, r.elapsed_seconds);
    }
  };
  ts.rollout_steps = rollout_steps;
  const TrainResult r = train(model, data, ts);
  std::printf(
      "RESULT ours: plain 23-500-500-24, %lld train / %lld val samples, %d epochs, batch %d, "
      "%d-step loss, %d thread(s): %.3f s, final train loss %.6f, final validation loss %.6f\n",
      static_cast<long long>(r.train_samples), static_cast<long long>(r.validation_samples), epochs,
      ts.batch_size, rollout_steps, threads, r.seconds, r.history.back().train_loss,
      r.final_validation_loss());
  if (members > 1) {
    double total = r.seconds;
    for (int m = 1; m < members; ++m) {
      PlainModelSettings ps;
      ps.seed = 1 + 1000 * static_cast<std::uint64_t>(m);
      PlainModel member(ps);
      member.set_normalizers(model.input_normalizer(), model.output_normalizer());
      TrainSettings ms = ts;
      ms.seed = ps.seed;
      ms.on_epoch = nullptr;
      total += train(member, data, ms).seconds;
    }
    std::printf("RESULT ensemble: %d members, %d-step loss, %d epochs, %d thread(s): %.3f s\n",
                members, rollout_steps, epochs, threads, total);
  }
  std::cout << "load average after: " << load_average() << "\n";
  return 0;
}
