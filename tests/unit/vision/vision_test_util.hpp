// Shared helpers for the roachlab_vision unit tests.
#pragma once

#include <cstdlib>
#include <filesystem>
#include <opencv2/core.hpp>
#include <opencv2/imgcodecs.hpp>
#include <stdexcept>
#include <string>
#include <vector>

#include "shared_data.hpp"

namespace roachlab::vision::test {

inline const std::vector<std::string>& terrain_names() {
  static const std::vector<std::string> names{"carpet", "gravel", "styrofoam", "turf"};
  return names;
}

struct RealImage {
  std::string name;  // e.g. "gravel_images_3"
  int label = 0;     // index into terrain_names()
  std::vector<unsigned char> bytes;
  cv::Mat bgr;
};

// The 40 onboard-camera photos (10 per terrain). Throws (via shared_path) if any is missing.
inline std::vector<RealImage> load_real_images() {
  std::vector<RealImage> out;
  const auto& names = terrain_names();
  for (int t = 0; t < static_cast<int>(names.size()); ++t) {
    for (int k = 0; k < 10; ++k) {
      RealImage img;
      img.name = names[t] + "_images_" + std::to_string(k);
      img.label = t;
      const std::string rel = "data/velociroach-lab/images/" + img.name + ".jpg";
      roachlab::test::shared_path(rel);  // clear error when the data is missing
      img.bytes = roachlab::test::read_shared_bytes(rel);
      img.bgr = cv::imdecode(img.bytes, cv::IMREAD_COLOR);
      if (img.bgr.empty()) {
        throw std::runtime_error("cannot decode " + rel);
      }
      out.push_back(std::move(img));
    }
  }
  return out;
}

// Root of Debian's libonnx-testdata (override with ROACHLAB_ONNX_TESTDATA).
inline std::filesystem::path onnx_testdata_root() {
  const char* env = std::getenv("ROACHLAB_ONNX_TESTDATA");
  const std::filesystem::path root =
      env != nullptr && *env != '\0' ? env : "/usr/share/libonnx-testdata/data";
  if (!std::filesystem::is_directory(root)) {
    throw std::runtime_error("ONNX test data not found at " + root.string() +
                             " (apt-get install libonnx-testdata, or set ROACHLAB_ONNX_TESTDATA)");
  }
  return root;
}

}  // namespace roachlab::vision::test
