// The configuration file: round trips and clear errors for bad files.
#include "roachlab/vision/config.hpp"

#include <gtest/gtest.h>
#include <unistd.h>

#include <filesystem>
#include <fstream>

namespace roachlab::vision {
namespace {

namespace fs = std::filesystem;

class ConfigFile : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = fs::temp_directory_path() /
           ("roachlab_vision_config_" + std::to_string(::getpid()) + "_" +
            ::testing::UnitTest::GetInstance()->current_test_info()->name());
    fs::create_directories(dir_);
  }
  void TearDown() override { fs::remove_all(dir_); }

  std::string write(const std::string& text, const std::string& name = "features.cfg") {
    const fs::path p = dir_ / name;
    std::ofstream(p) << text;
    return p.string();
  }

  // Loads `text` and returns the ConfigError message ("" if it loaded).
  std::string error_of(const std::string& text) {
    try {
      load_config(write(text));
    } catch (const ConfigError& e) {
      return e.what();
    }
    return "";
  }

  fs::path dir_;
};

VisionSettings fitted_texture_config() {
  VisionSettings c = default_config("texture");
  c.raw_dim = 3;
  c.raw_norm.mean = {0.1f, -2.5e-7f, 1234.5678f};
  c.raw_norm.stddev = {1.0f / 3.0f, 2.0f, 7e-3f};
  c.projection_dim = 2;
  c.projected_norm.mean = {3.14159274f, -0.0f};
  c.projected_norm.stddev = {0.5f, 1e-10f};
  return c;
}

const char* kMinimal =
    "roachlab-vision-features 1\n"
    "extractor = texture\n"
    "projection.dim = 5\n"
    "projection.seed = 0\n"
    "standardise_raw = true\n";

TEST_F(ConfigFile, DefaultsMatchThePaper) {
  const VisionSettings t = default_config("texture");
  EXPECT_EQ(t.projection_dim, 5);
  EXPECT_EQ(t.projection_seed, 0u);
  EXPECT_TRUE(t.standardise_raw);
  EXPECT_EQ(t.texture.width, 227);
  const VisionSettings c = default_config("cnn");
  EXPECT_FALSE(c.standardise_raw);
  EXPECT_EQ(c.cnn.input_width, 227);
  EXPECT_DOUBLE_EQ(c.cnn.mean_rgb[0], 123.68);
  EXPECT_DOUBLE_EQ(c.cnn.mean_rgb[2], 103.939);
  EXPECT_THROW(default_config("sift"), ConfigError);
}

TEST_F(ConfigFile, FittedTextureConfigRoundTripsExactly) {
  const VisionSettings c = fitted_texture_config();
  const std::string path = (dir_ / "a.cfg").string();
  save_config(c, path);
  const VisionSettings r = load_config(path);
  EXPECT_EQ(r.extractor, "texture");
  EXPECT_EQ(r.projection_dim, 2);
  EXPECT_EQ(r.raw_dim, 3);
  EXPECT_EQ(r.raw_norm.mean, c.raw_norm.mean);  // bit-exact floats
  EXPECT_EQ(r.raw_norm.stddev, c.raw_norm.stddev);
  EXPECT_EQ(r.projected_norm.mean, c.projected_norm.mean);
  EXPECT_EQ(r.projected_norm.stddev, c.projected_norm.stddev);
  EXPECT_EQ(to_text(r), to_text(c));
}

TEST_F(ConfigFile, CnnConfigRoundTripsAndResolvesRelativeModelPaths) {
  VisionSettings c = default_config("cnn");
  c.cnn.model_path = "models/alexnet.onnx";
  c.cnn.output_layer = "fc8";
  c.cnn.input_width = 224;
  c.cnn.input_height = 224;
  c.cnn.scale = 1.0 / 255.0;
  c.cnn.mean_rgb = {0.485, 0.456, 0.406};
  c.cnn.std_rgb = {0.229, 0.224, 0.225};
  c.cnn.swap_rb = true;
  c.projection_seed = 4000000000u;
  const std::string path = (dir_ / "cnn.cfg").string();
  save_config(c, path);
  const VisionSettings r = load_config(path);
  EXPECT_EQ(r.cnn.model_path, (dir_ / "models/alexnet.onnx").lexically_normal().string());
  EXPECT_EQ(r.cnn.output_layer, "fc8");
  EXPECT_EQ(r.cnn.input_width, 224);
  EXPECT_DOUBLE_EQ(r.cnn.scale, 1.0 / 255.0);
  EXPECT_DOUBLE_EQ(r.cnn.std_rgb[1], 0.224);
  EXPECT_TRUE(r.cnn.swap_rb);
  EXPECT_FALSE(r.standardise_raw);
  EXPECT_EQ(r.projection_seed, 4000000000u);
  EXPECT_FALSE(r.fitted());
}

TEST_F(ConfigFile, MinimalFileLoadsWithCommentsAndBlankLines) {
  const VisionSettings c =
      load_config(write(std::string("# a comment\n\n") + kMinimal + "texture.width = 128   \r\n"));
  EXPECT_EQ(c.texture.width, 128);
  EXPECT_EQ(c.texture.height, 227);
  EXPECT_FALSE(c.fitted());
}

TEST_F(ConfigFile, BadFilesAreClearErrors) {
  EXPECT_NE(error_of("").find("empty file"), std::string::npos);
  EXPECT_NE(error_of("hello 1\n").find("not a roachlab vision feature file"), std::string::npos);
  EXPECT_NE(error_of("roachlab-vision-features 2\n").find("unsupported format version '2'"),
            std::string::npos);
  const std::string base = kMinimal;
  EXPECT_NE(error_of(base + "projection.seed = 1\n").find(":6: duplicate key 'projection.seed'"),
            std::string::npos);
  EXPECT_NE(error_of(base + "colour = red\n").find(":6: unexpected key 'colour'"),
            std::string::npos);
  EXPECT_NE(error_of(base + "no equals sign\n").find(":6: expected 'key = value'"),
            std::string::npos);
  EXPECT_NE(error_of(base + "texture.width = wide\n").find("'texture.width': 'wide' is not an"),
            std::string::npos);
  EXPECT_NE(error_of(base + "texture.width = 3\n").find("outside [16, 4096]"), std::string::npos);
  EXPECT_NE(error_of("roachlab-vision-features 1\nextractor = texture\nprojection.dim = 64\n"
                     "projection.seed = 0\nstandardise_raw = true\n")
                .find("'projection.dim': 64 is outside [1, 63]"),
            std::string::npos);
  EXPECT_NE(error_of("roachlab-vision-features 1\nextractor = texture\nprojection.seed = 0\n"
                     "standardise_raw = true\n")
                .find("missing required key 'projection.dim'"),
            std::string::npos);
  EXPECT_NE(error_of("roachlab-vision-features 1\nextractor = sift\n").find("unknown extractor"),
            std::string::npos);
  EXPECT_NE(error_of(base + "cnn.model = x.onnx\n").find("cnn.* keys need extractor = cnn"),
            std::string::npos);
  EXPECT_NE(error_of("roachlab-vision-features 1\nextractor = cnn\nprojection.dim = 5\n"
                     "projection.seed = 0\nstandardise_raw = false\n")
                .find("missing required key 'cnn.model'"),
            std::string::npos);
  EXPECT_NE(error_of("roachlab-vision-features 1\nextractor = texture\nprojection.dim = 5\n"
                     "projection.seed = 0\nstandardise_raw = yes\n")
                .find("is not true or false"),
            std::string::npos);
  EXPECT_NE(error_of(base + "projection.generator = xorshift\n").find("not supported"),
            std::string::npos);
  // Fitted statistics: wrong lengths, bad numbers, missing parts.
  const std::string fitted = to_text(fitted_texture_config());
  auto replace = [&](const std::string& from, const std::string& to) {
    std::string t = fitted;
    t.replace(t.find(from), from.size(), to);
    return t;
  };
  EXPECT_NE(error_of(replace("raw_dim = 3", "raw_dim = 4"))
                .find("'raw_mean' has 3 values, "
                      "expected 4"),
            std::string::npos);
  EXPECT_NE(error_of(replace("projected_std = 0.5", "projected_std = 0.5x"))
                .find("'projected_std': '0.5x' is not a finite number"),
            std::string::npos);
  EXPECT_NE(error_of(replace("projected_std = 0.5", "projected_std = nan")).find("not a finite"),
            std::string::npos);
  EXPECT_NE(error_of(replace("projected_std = 0.5", "projected_std = -0.5"))
                .find("positive standard deviations"),
            std::string::npos);
  EXPECT_NE(error_of(replace("raw_dim = 3\n", "")).find("fitted statistics need raw_dim"),
            std::string::npos);
  EXPECT_NE(error_of(base + "raw_dim = 2\nraw_mean = 1 2\nraw_std = 1 1\n")
                .find("missing required key 'projected_mean'"),
            std::string::npos);
  // A missing file names the path.
  try {
    load_config((dir_ / "nope.cfg").string());
    FAIL() << "no error for a missing file";
  } catch (const ConfigError& e) {
    EXPECT_NE(std::string(e.what()).find("nope.cfg: cannot open"), std::string::npos);
  }
}

TEST_F(ConfigFile, InvalidConfigsAreNotSaved) {
  VisionSettings c = default_config("texture");
  c.projection_dim = 0;
  EXPECT_THROW(save_config(c, (dir_ / "x.cfg").string()), ConfigError);
  c = fitted_texture_config();
  c.raw_norm.mean.pop_back();
  EXPECT_THROW(to_text(c), ConfigError);
  EXPECT_FALSE(fs::exists(dir_ / "x.cfg"));
}

}  // namespace
}  // namespace roachlab::vision
