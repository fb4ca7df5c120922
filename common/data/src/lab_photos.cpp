#include "roachlab/data/lab_photos.hpp"

#include <algorithm>
#include <opencv2/imgcodecs.hpp>
#include <stdexcept>
#include <string>

#include "roachlab/core/splitmix64.hpp"
#include "roachlab/data/training_data.hpp"

namespace roachlab::data {

std::map<std::int32_t, std::vector<cv::Mat>> read_lab_photos(
    const std::filesystem::path& dir, const std::vector<std::string>& terrain_names) {
  std::error_code ec;
  if (!std::filesystem::is_directory(dir, ec))
    throw std::runtime_error("photo folder " + dir.string() + " does not exist");
  std::map<std::int32_t, std::vector<std::pair<long, std::filesystem::path>>> found;
  for (const auto& entry : std::filesystem::directory_iterator(dir)) {
    const std::string name = entry.path().filename().string();
    const std::string ext = entry.path().extension().string();
    if (ext != ".jpg" && ext != ".png")
      continue;
    for (std::size_t label = 0; label < terrain_names.size(); ++label) {
      const std::string prefix = terrain_names[label] + "_images_";
      if (name.rfind(prefix, 0) != 0)
        continue;
      const std::string number = name.substr(prefix.size(), name.size() - prefix.size() - 4);
      if (number.empty() || !std::all_of(number.begin(), number.end(), ::isdigit))
        continue;
      found[static_cast<std::int32_t>(label)].emplace_back(std::stol(number), entry.path());
    }
  }
  std::map<std::int32_t, std::vector<cv::Mat>> out;
  for (auto& [label, files] : found) {
    std::sort(files.begin(), files.end());
    for (const auto& [k, path] : files) {
      cv::Mat img = cv::imread(path.string(), cv::IMREAD_COLOR);
      if (img.empty())
        throw std::runtime_error("cannot decode photo " + path.string());
      out[label].push_back(img);
    }
  }
  return out;
}

void attach_photo_features(Dataset& ds, const std::map<std::int32_t, std::vector<cv::Mat>>& photos,
                           vision::FeaturePipeline& pipeline, std::uint64_t seed) {
  std::vector<cv::Mat> all;
  for (const auto& [label, images] : photos)
    all.insert(all.end(), images.begin(), images.end());
  if (all.size() < 2)
    throw std::invalid_argument("attach_photo_features: need at least 2 photos to fit on");
  for (const RolloutRange& r : rollout_ranges(ds)) {
    const auto it = photos.find(ds.terrain[r.begin]);
    if (it == photos.end() || it->second.empty())
      throw std::invalid_argument(
          "attach_photo_features: no photo of terrain " +
          (ds.terrain[r.begin] >= 0 &&
                   ds.terrain[r.begin] < static_cast<std::int32_t>(ds.info.terrain_names.size())
               ? ds.info.terrain_names[static_cast<std::size_t>(ds.terrain[r.begin])]
               : std::to_string(ds.terrain[r.begin])));
  }
  pipeline.fit_normalisation(all);
  std::map<std::int32_t, std::vector<std::vector<float>>> features;
  for (const auto& [label, images] : photos)
    for (const cv::Mat& img : images)
      features[label].push_back(pipeline.features(img));
  set_rollout_features(
      ds, pipeline.output_dim(), pipeline.label(), [&](std::int32_t rollout, std::int32_t terrain) {
        const auto& list = features.at(terrain);
        const std::size_t pick =
            core::splitmix64(static_cast<std::uint64_t>(rollout) ^ (seed << 32)) % list.size();
        return list[pick];
      });
}

}  // namespace roachlab::data
