#include "roachlab/vision/evaluation.hpp"

#include <cmath>
#include <cstdio>
#include <limits>
#include <stdexcept>

namespace roachlab::vision {

int ConfusionMatrix::total() const {
  int n = 0;
  for (const auto& row : counts) {
    for (int v : row) {
      n += v;
    }
  }
  return n;
}

int ConfusionMatrix::correct() const {
  int n = 0;
  for (std::size_t k = 0; k < counts.size(); ++k) {
    n += counts[k][k];
  }
  return n;
}

double ConfusionMatrix::accuracy() const {
  const int n = total();
  return n > 0 ? static_cast<double>(correct()) / n : 0.0;
}

std::string ConfusionMatrix::to_markdown() const {
  std::string s = "| true \\ predicted |";
  for (const auto& c : classes) {
    s += " " + c + " |";
  }
  s += "\n|---|";
  for (std::size_t k = 0; k < classes.size(); ++k) {
    s += "---|";
  }
  s += "\n";
  for (std::size_t r = 0; r < classes.size(); ++r) {
    s += "| " + classes[r] + " |";
    for (int v : counts[r]) {
      s += " " + std::to_string(v) + " |";
    }
    s += "\n";
  }
  char buf[96];
  std::snprintf(buf, sizeof buf, "accuracy %d/%d = %.1f%%\n", correct(), total(),
                100.0 * accuracy());
  return s + buf;
}

std::vector<std::vector<float>> class_centroids(const std::vector<std::vector<float>>& rows,
                                                const std::vector<int>& labels, int num_classes) {
  if (rows.size() != labels.size()) {
    throw std::invalid_argument("class_centroids: rows and labels differ in length");
  }
  std::vector<std::vector<double>> sum(num_classes);
  std::vector<int> n(num_classes, 0);
  for (std::size_t i = 0; i < rows.size(); ++i) {
    const int c = labels[i];
    if (c < 0 || c >= num_classes) {
      throw std::invalid_argument("class_centroids: label out of range");
    }
    if (sum[c].empty()) {
      sum[c].assign(rows[i].size(), 0.0);
    }
    if (sum[c].size() != rows[i].size()) {
      throw std::invalid_argument("class_centroids: rows differ in length");
    }
    for (std::size_t k = 0; k < rows[i].size(); ++k) {
      sum[c][k] += rows[i][k];
    }
    ++n[c];
  }
  std::vector<std::vector<float>> centroids(num_classes);
  for (int c = 0; c < num_classes; ++c) {
    for (double v : sum[c]) {
      centroids[c].push_back(static_cast<float>(v / n[c]));
    }
  }
  return centroids;
}

int nearest_centroid(const std::vector<std::vector<float>>& centroids,
                     const std::vector<float>& x) {
  int best = -1;
  double best_d = std::numeric_limits<double>::infinity();
  for (std::size_t c = 0; c < centroids.size(); ++c) {
    if (centroids[c].empty()) {
      continue;
    }
    if (centroids[c].size() != x.size()) {
      throw std::invalid_argument("nearest_centroid: sample and centroid differ in length");
    }
    double d = 0.0;
    for (std::size_t k = 0; k < x.size(); ++k) {
      const double e = static_cast<double>(x[k]) - centroids[c][k];
      d += e * e;
    }
    if (d < best_d) {
      best_d = d;
      best = static_cast<int>(c);
    }
  }
  if (best < 0) {
    throw std::invalid_argument("nearest_centroid: no non-empty centroid");
  }
  return best;
}

ConfusionMatrix leave_one_out_nearest_centroid(const std::vector<std::vector<float>>& samples,
                                               const std::vector<int>& labels,
                                               const std::vector<std::string>& classes,
                                               const FoldTransform& transform) {
  if (samples.size() != labels.size() || samples.size() < 2) {
    throw std::invalid_argument("leave_one_out: need >= 2 samples with one label each");
  }
  const int k = static_cast<int>(classes.size());
  ConfusionMatrix cm;
  cm.classes = classes;
  cm.counts.assign(k, std::vector<int>(k, 0));
  std::vector<std::vector<float>> train, train_out;
  std::vector<int> train_labels;
  std::vector<float> held_out;
  for (std::size_t i = 0; i < samples.size(); ++i) {
    train.clear();
    train_labels.clear();
    for (std::size_t j = 0; j < samples.size(); ++j) {
      if (j != i) {
        train.push_back(samples[j]);
        train_labels.push_back(labels[j]);
      }
    }
    if (transform) {
      train_out.clear();
      held_out.clear();
      transform(train, samples[i], train_out, held_out);
    } else {
      train_out = train;
      held_out = samples[i];
    }
    const auto centroids = class_centroids(train_out, train_labels, k);
    ++cm.counts[labels[i]][nearest_centroid(centroids, held_out)];
  }
  return cm;
}

double distance(const std::vector<float>& a, const std::vector<float>& b) {
  if (a.size() != b.size())
    throw std::invalid_argument("distance: vectors of different sizes");
  double d2 = 0.0;
  for (std::size_t i = 0; i < a.size(); ++i) {
    const double d = static_cast<double>(a[i]) - b[i];
    d2 += d * d;
  }
  return std::sqrt(d2);
}

int nearest_row(const std::vector<std::vector<float>>& rows, const std::vector<float>& x, int skip,
                double* dist) {
  int best = -1;
  double best_d = 0.0;
  for (std::size_t i = 0; i < rows.size(); ++i) {
    if (static_cast<int>(i) == skip)
      continue;
    const double d = distance(rows[i], x);
    if (best < 0 || d < best_d) {
      best = static_cast<int>(i);
      best_d = d;
    }
  }
  if (dist != nullptr)
    *dist = best_d;
  return best;
}

ConfusionMatrix leave_one_out_nearest_neighbour(const std::vector<std::vector<float>>& samples,
                                                const std::vector<int>& labels,
                                                const std::vector<std::string>& classes) {
  if (samples.size() != labels.size() || samples.size() < 2)
    throw std::invalid_argument("leave_one_out: need >= 2 samples with one label each");
  const int k = static_cast<int>(classes.size());
  ConfusionMatrix cm;
  cm.classes = classes;
  cm.counts.assign(k, std::vector<int>(k, 0));
  for (std::size_t i = 0; i < samples.size(); ++i) {
    const int j = nearest_row(samples, samples[i], static_cast<int>(i));
    ++cm.counts[labels[i]][labels[static_cast<std::size_t>(j)]];
  }
  return cm;
}

}  // namespace roachlab::vision
