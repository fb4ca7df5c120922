// One file for "extractor + projection + normalisation": the configuration of a feature
// pipeline together with its fitted normalisation statistics.
//
// File format (text, UTF-8, one "key = value" per line, '#' starts a comment line):
//   roachlab-vision-features 1          <- first non-comment line: magic and format version
//   extractor = texture
//   texture.width = 227
//   ...
//   raw_mean = 0.1 0.2 ...              <- vectors: space-separated floats (9 significant digits)
// Every key may appear at most once; unknown keys, missing required keys, malformed numbers and
// vectors of the wrong length are ConfigError("<path>:<line>: ..."). Full key list: docs/vision.md.
#pragma once

#include <cstdint>
#include <stdexcept>
#include <string>

#include "roachlab/vision/cnn.hpp"
#include "roachlab/vision/projection.hpp"
#include "roachlab/vision/texture.hpp"

namespace roachlab::vision {

inline constexpr int kConfigFormatVersion = 1;
inline constexpr const char* kConfigMagic = "roachlab-vision-features";
// TerrainFeatures.features holds at most 64 floats: d projected values + the constant 1.
inline constexpr int kMaxProjectionDim = 63;

class ConfigError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

struct VisionSettings {
  std::string extractor = "texture";  // extractor: "texture" | "cnn"
  TextureSettings texture;            // texture.*
  CnnSettings cnn;                    // cnn.*

  int projection_dim = 5;             // projection.dim: d (the paper: 5)
  std::uint32_t projection_seed = 0;  // projection.seed (the paper: 0)
  // standardise_raw: standardise the raw descriptor (fitted) before projecting. On for texture,
  // whose values have very different scales; off reproduces the paper's AlexNet path (raw fc8
  // values projected directly).
  bool standardise_raw = true;

  // ---- fitted state (written by FeaturePipeline::fit_normalisation) ----
  int raw_dim = 0;                 // raw_dim: length of the raw descriptor (0 = not fitted)
  Standardisation raw_norm;        // raw_mean / raw_std (only when standardise_raw)
  Standardisation projected_norm;  // projected_mean / projected_std (d values)

  bool fitted() const { return !projected_norm.empty(); }
};

// Defaults for an extractor kind: "texture" (standardise_raw on) or "cnn" (standardise_raw off,
// as in the paper). Throws ConfigError for other names.
VisionSettings default_config(const std::string& extractor);

// Checks ranges and consistency (sizes, d in [1, kMaxProjectionDim], fitted vectors' lengths).
// Throws ConfigError naming `origin` and the key.
void validate(const VisionSettings& config, const std::string& origin = "config");

std::string to_text(const VisionSettings& config);
// `base_dir`: a relative cnn.model is resolved against it (load_config passes the file's folder).
VisionSettings parse_config(const std::string& text, const std::string& origin = "<text>",
                            const std::string& base_dir = "");

void save_config(const VisionSettings& config, const std::string& path);
VisionSettings load_config(const std::string& path);

}  // namespace roachlab::vision
