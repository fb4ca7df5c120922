// Leave-one-out nearest-centroid classification, used to check that features tell terrains apart.
#pragma once

#include <functional>
#include <string>
#include <vector>

namespace roachlab::vision {

struct ConfusionMatrix {
  std::vector<std::string> classes;
  std::vector<std::vector<int>> counts;  // counts[true][predicted]

  int total() const;
  int correct() const;
  double accuracy() const;
  // A Markdown table: rows = true class, columns = predicted class.
  std::string to_markdown() const;
};

// Called once per fold with the training rows (every sample but the held-out one) and the
// held-out row; writes their transformed versions (e.g. after fitting a standardisation on the
// training rows only). An empty function means no transformation.
using FoldTransform = std::function<void(
    const std::vector<std::vector<float>>& train, const std::vector<float>& held_out,
    std::vector<std::vector<float>>& train_out, std::vector<float>& held_out_out)>;

// For each sample: transform, compute class centroids of the training rows, predict the class of
// the nearest centroid (Euclidean; ties go to the lower class index). labels in [0, classes).
ConfusionMatrix leave_one_out_nearest_centroid(const std::vector<std::vector<float>>& samples,
                                               const std::vector<int>& labels,
                                               const std::vector<std::string>& classes,
                                               const FoldTransform& transform = {});

// The same with the nearest single training sample (1-NN, Euclidean; ties to the lower index).
ConfusionMatrix leave_one_out_nearest_neighbour(const std::vector<std::vector<float>>& samples,
                                                const std::vector<int>& labels,
                                                const std::vector<std::string>& classes);
// Index of the row of `rows` nearest to `x` (Euclidean), skipping row `skip` (-1: none), and its
// distance; -1 when there is none.
int nearest_row(const std::vector<std::vector<float>>& rows, const std::vector<float>& x,
                int skip = -1, double* distance = nullptr);
// Euclidean distance of two vectors of the same size.
double distance(const std::vector<float>& a, const std::vector<float>& b);
// Nearest centroid of `x` among `centroids` (same rule as above).
int nearest_centroid(const std::vector<std::vector<float>>& centroids, const std::vector<float>& x);
// Per-class means of `rows`; classes without rows get an empty centroid (never nearest).
std::vector<std::vector<float>> class_centroids(const std::vector<std::vector<float>>& rows,
                                                const std::vector<int>& labels, int num_classes);

}  // namespace roachlab::vision
