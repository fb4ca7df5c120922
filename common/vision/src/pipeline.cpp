#include "roachlab/vision/pipeline.hpp"

#include <stdexcept>

namespace roachlab::vision {

FeaturePipeline::FeaturePipeline(VisionSettings config) : config_(std::move(config)) {
  validate(config_, "feature pipeline");
  extractor_ = make_extractor(config_);
  if (config_.fitted() && config_.raw_dim != extractor_->dim()) {
    throw ConfigError("feature pipeline: fitted statistics are for raw_dim " +
                      std::to_string(config_.raw_dim) + " but extractor " + extractor_->version() +
                      " produces " + std::to_string(extractor_->dim()) + " values");
  }
  projection_ =
      RandomProjection(extractor_->dim(), config_.projection_dim, config_.projection_seed);
}

FeaturePipeline FeaturePipeline::load(const std::string& path) {
  return FeaturePipeline(load_config(path));
}

void FeaturePipeline::save(const std::string& path) const {
  save_config(config_, path);
}

std::string FeaturePipeline::label() const {
  return extractor_->version() + "+proj" + std::to_string(config_.projection_dim);
}

void FeaturePipeline::fit_normalisation(const std::vector<cv::Mat>& images) {
  std::vector<std::vector<float>> raw(images.size());
  for (std::size_t i = 0; i < images.size(); ++i) {
    extract_raw(images[i], raw[i]);
  }
  fit_normalisation_raw(raw);
}

void FeaturePipeline::fit_normalisation_raw(const std::vector<std::vector<float>>& raw) {
  if (raw.size() < 2) {
    throw std::invalid_argument("fit_normalisation needs at least 2 images, got " +
                                std::to_string(raw.size()));
  }
  for (const auto& r : raw) {
    if (static_cast<int>(r.size()) != extractor_->dim()) {
      throw std::invalid_argument("fit_normalisation: raw descriptor has " +
                                  std::to_string(r.size()) + " values, extractor produces " +
                                  std::to_string(extractor_->dim()));
    }
  }
  Standardisation raw_norm;
  if (config_.standardise_raw) {
    raw_norm = Standardisation::fit(raw);
  }
  std::vector<std::vector<float>> projected(raw.size());
  std::vector<float> tmp;
  for (std::size_t i = 0; i < raw.size(); ++i) {
    tmp = raw[i];
    if (!raw_norm.empty()) {
      raw_norm.apply(tmp);
    }
    projection_.apply(tmp, projected[i]);
  }
  config_.projected_norm = Standardisation::fit(projected);
  config_.raw_norm = std::move(raw_norm);
  config_.raw_dim = extractor_->dim();
}

void FeaturePipeline::extract_raw(const cv::Mat& image, std::vector<float>& raw) {
  extractor_->extract(image, raw);
}

void FeaturePipeline::project(const std::vector<float>& raw, std::vector<float>& projected) const {
  if (!config_.standardise_raw) {
    projection_.apply(raw, projected);
    return;
  }
  if (config_.raw_norm.empty()) {
    throw std::logic_error("feature pipeline: standardise_raw needs fit_normalisation() first");
  }
  std_scratch_ = raw;
  config_.raw_norm.apply(std_scratch_);
  projection_.apply(std_scratch_, projected);
}

void FeaturePipeline::features_from_raw(const std::vector<float>& raw,
                                        std::vector<float>& out) const {
  if (!config_.fitted()) {
    throw std::logic_error(
        "feature pipeline: call fit_normalisation() (or load a fitted file) "
        "before computing features");
  }
  project(raw, out);
  config_.projected_norm.apply(out);
  out.push_back(1.0f);
}

void FeaturePipeline::features(const cv::Mat& image, std::vector<float>& out) {
  extract_raw(image, raw_scratch_);
  features_from_raw(raw_scratch_, out);
}

std::vector<float> FeaturePipeline::features(const cv::Mat& image) {
  std::vector<float> out;
  features(image, out);
  return out;
}

}  // namespace roachlab::vision
