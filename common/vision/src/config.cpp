#include "roachlab/vision/config.hpp"

#include <cerrno>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <map>
#include <sstream>

namespace roachlab::vision {
namespace {

constexpr const char* kGenerator = "mt19937-numpy-uniform";

std::string trim(const std::string& s) {
  const auto b = s.find_first_not_of(" \t\r");
  if (b == std::string::npos) {
    return {};
  }
  const auto e = s.find_last_not_of(" \t\r");
  return s.substr(b, e - b + 1);
}

std::string fmt_float(float v) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.9g", static_cast<double>(v));
  return buf;
}

std::string fmt_double(double v) {
  char buf[40];
  std::snprintf(buf, sizeof buf, "%.17g", v);
  return buf;
}

std::string fmt_floats(const std::vector<float>& v) {
  std::string s;
  for (std::size_t k = 0; k < v.size(); ++k) {
    s += (k ? " " : "") + fmt_float(v[k]);
  }
  return s;
}

struct Entry {
  std::string value;
  int line = 0;
  bool used = false;
};

class Parser {
 public:
  Parser(const std::string& origin, std::map<std::string, Entry>& entries)
      : origin_(origin), entries_(entries) {}

  [[noreturn]] void fail(int line, const std::string& what) const {
    throw ConfigError(origin_ + (line > 0 ? ":" + std::to_string(line) : std::string()) + ": " +
                      what);
  }

  bool has(const std::string& key) const { return entries_.count(key) != 0; }

  Entry* find(const std::string& key) {
    auto it = entries_.find(key);
    if (it == entries_.end()) {
      return nullptr;
    }
    it->second.used = true;
    return &it->second;
  }

  Entry& require(const std::string& key) {
    Entry* e = find(key);
    if (e == nullptr) {
      fail(0, "missing required key '" + key + "'");
    }
    return *e;
  }

  double to_double(const Entry& e, const std::string& key) const {
    const char* s = e.value.c_str();
    char* end = nullptr;
    errno = 0;
    const double v = std::strtod(s, &end);
    if (e.value.empty() || end != s + e.value.size() || errno == ERANGE || !std::isfinite(v)) {
      fail(e.line, "'" + key + "': '" + e.value + "' is not a finite number");
    }
    return v;
  }

  long long to_int(const Entry& e, const std::string& key, long long lo, long long hi) const {
    const char* s = e.value.c_str();
    char* end = nullptr;
    errno = 0;
    const long long v = std::strtoll(s, &end, 10);
    if (e.value.empty() || end != s + e.value.size() || errno == ERANGE) {
      fail(e.line, "'" + key + "': '" + e.value + "' is not an integer");
    }
    if (v < lo || v > hi) {
      fail(e.line, "'" + key + "': " + e.value + " is outside [" + std::to_string(lo) + ", " +
                       std::to_string(hi) + "]");
    }
    return v;
  }

  bool to_bool(const Entry& e, const std::string& key) const {
    if (e.value == "true") {
      return true;
    }
    if (e.value == "false") {
      return false;
    }
    fail(e.line, "'" + key + "': '" + e.value + "' is not true or false");
  }

  std::vector<float> to_floats(const Entry& e, const std::string& key, std::size_t expected) const {
    std::vector<float> out;
    std::istringstream in(e.value);
    std::string tok;
    while (in >> tok) {
      Entry one{tok, e.line, true};
      const double v = to_double(one, key);
      if (std::abs(v) > 3.0e38) {
        fail(e.line, "'" + key + "': " + tok + " does not fit a float");
      }
      out.push_back(static_cast<float>(v));
    }
    if (out.size() != expected) {
      fail(e.line, "'" + key + "' has " + std::to_string(out.size()) + " values, expected " +
                       std::to_string(expected));
    }
    return out;
  }

  // Optional helpers: leave `v` unchanged when the key is absent.
  void opt_int(const std::string& key, int& v, long long lo, long long hi) {
    if (Entry* e = find(key)) {
      v = static_cast<int>(to_int(*e, key, lo, hi));
    }
  }
  void opt_double(const std::string& key, double& v) {
    if (Entry* e = find(key)) {
      v = to_double(*e, key);
    }
  }
  void opt_bool(const std::string& key, bool& v) {
    if (Entry* e = find(key)) {
      v = to_bool(*e, key);
    }
  }
  void opt_string(const std::string& key, std::string& v) {
    if (Entry* e = find(key)) {
      v = e->value;
    }
  }
  void opt_rgb(const std::string& key, std::array<double, 3>& v) {
    if (Entry* e = find(key)) {
      std::istringstream in(e->value);
      std::vector<double> values;
      std::string tok;
      while (in >> tok) {
        values.push_back(to_double(Entry{tok, e->line, true}, key));
      }
      if (values.size() != 3) {
        fail(e->line,
             "'" + key + "' has " + std::to_string(values.size()) + " values, expected 3 (R G B)");
      }
      v = {values[0], values[1], values[2]};
    }
  }

 private:
  const std::string& origin_;
  std::map<std::string, Entry>& entries_;
};

}  // namespace

VisionSettings default_config(const std::string& extractor) {
  VisionSettings c;
  if (extractor == "texture") {
    c.extractor = "texture";
    c.standardise_raw = true;
  } else if (extractor == "cnn") {
    c.extractor = "cnn";
    c.standardise_raw = false;
  } else {
    throw ConfigError("unknown extractor '" + extractor + "' (expected texture or cnn)");
  }
  return c;
}

void validate(const VisionSettings& c, const std::string& origin) {
  auto fail = [&](const std::string& what) { throw ConfigError(origin + ": " + what); };
  if (c.extractor != "texture" && c.extractor != "cnn") {
    fail("extractor: unknown extractor '" + c.extractor + "' (expected texture or cnn)");
  }
  if (c.texture.width < 16 || c.texture.width > 4096 || c.texture.height < 16 ||
      c.texture.height > 4096) {
    fail("texture.width/texture.height must be within 16..4096");
  }
  if (c.extractor == "cnn") {
    if (c.cnn.model_path.empty()) {
      fail("cnn.model is required for extractor cnn");
    }
    if (c.cnn.input_width < 1 || c.cnn.input_width > 4096 || c.cnn.input_height < 1 ||
        c.cnn.input_height > 4096) {
      fail("cnn.input_width/cnn.input_height must be within 1..4096");
    }
    for (double s : c.cnn.std_rgb) {
      if (!(s > 0.0) || !std::isfinite(s)) {
        fail("cnn.std_rgb values must be positive");
      }
    }
    if (!(c.cnn.scale > 0.0) || !std::isfinite(c.cnn.scale)) {
      fail("cnn.scale must be positive");
    }
  }
  if (c.projection_dim < 1 || c.projection_dim > kMaxProjectionDim) {
    fail("projection.dim must be within 1.." + std::to_string(kMaxProjectionDim));
  }
  if (c.raw_dim < 0) {
    fail("raw_dim must not be negative");
  }
  const bool fitted = c.raw_dim > 0;
  if (fitted != c.fitted()) {
    fail("raw_dim and projected_mean/projected_std must be set together");
  }
  if (fitted) {
    if (c.projected_norm.dim() != c.projection_dim ||
        c.projected_norm.stddev.size() != c.projected_norm.mean.size()) {
      fail("projected_mean/projected_std must have projection.dim values");
    }
    if (c.standardise_raw) {
      if (c.raw_norm.dim() != c.raw_dim || c.raw_norm.stddev.size() != c.raw_norm.mean.size()) {
        fail("raw_mean/raw_std must have raw_dim values when standardise_raw is true");
      }
    } else if (!c.raw_norm.empty()) {
      fail("raw_mean/raw_std are only allowed when standardise_raw is true");
    }
    for (const auto* s : {&c.raw_norm, &c.projected_norm}) {
      for (std::size_t k = 0; k < s->mean.size(); ++k) {
        if (!std::isfinite(s->mean[k]) || !(s->stddev[k] > 0.0f) || !std::isfinite(s->stddev[k])) {
          fail("normalisation statistics must be finite with positive standard deviations");
        }
      }
    }
  } else if (!c.raw_norm.empty()) {
    fail("raw_mean/raw_std given without raw_dim");
  }
}

std::string to_text(const VisionSettings& c) {
  validate(c, "to_text");
  for (const std::string* s : {&c.cnn.model_path, &c.cnn.output_layer}) {
    if (s->find_first_of("\n\r") != std::string::npos || trim(*s) != *s) {
      throw ConfigError(
          "to_text: cnn.model/cnn.output_layer must not contain line breaks or "
          "leading/trailing spaces");
    }
  }
  std::ostringstream o;
  o << "# roachlab vision feature pipeline: extractor + projection + normalisation\n";
  o << kConfigMagic << " " << kConfigFormatVersion << "\n";
  o << "extractor = " << c.extractor << "\n";
  o << "texture.width = " << c.texture.width << "\n";
  o << "texture.height = " << c.texture.height << "\n";
  if (c.extractor == "cnn") {
    o << "cnn.model = " << c.cnn.model_path << "\n";
    o << "cnn.output_layer = " << c.cnn.output_layer << "\n";
    o << "cnn.input_width = " << c.cnn.input_width << "\n";
    o << "cnn.input_height = " << c.cnn.input_height << "\n";
    o << "cnn.scale = " << fmt_double(c.cnn.scale) << "\n";
    o << "cnn.mean_rgb = " << fmt_double(c.cnn.mean_rgb[0]) << " " << fmt_double(c.cnn.mean_rgb[1])
      << " " << fmt_double(c.cnn.mean_rgb[2]) << "\n";
    o << "cnn.std_rgb = " << fmt_double(c.cnn.std_rgb[0]) << " " << fmt_double(c.cnn.std_rgb[1])
      << " " << fmt_double(c.cnn.std_rgb[2]) << "\n";
    o << "cnn.swap_rb = " << (c.cnn.swap_rb ? "true" : "false") << "\n";
  }
  o << "projection.generator = " << kGenerator << "\n";
  o << "projection.dim = " << c.projection_dim << "\n";
  o << "projection.seed = " << c.projection_seed << "\n";
  o << "standardise_raw = " << (c.standardise_raw ? "true" : "false") << "\n";
  if (c.fitted()) {
    o << "# fitted normalisation statistics\n";
    o << "raw_dim = " << c.raw_dim << "\n";
    if (c.standardise_raw) {
      o << "raw_mean = " << fmt_floats(c.raw_norm.mean) << "\n";
      o << "raw_std = " << fmt_floats(c.raw_norm.stddev) << "\n";
    }
    o << "projected_mean = " << fmt_floats(c.projected_norm.mean) << "\n";
    o << "projected_std = " << fmt_floats(c.projected_norm.stddev) << "\n";
  }
  return o.str();
}

VisionSettings parse_config(const std::string& text, const std::string& origin,
                            const std::string& base_dir) {
  std::map<std::string, Entry> entries;
  Parser p(origin, entries);
  std::istringstream in(text);
  std::string raw_line;
  int line_no = 0;
  bool have_magic = false;
  while (std::getline(in, raw_line)) {
    ++line_no;
    const std::string line = trim(raw_line);
    if (line.empty() || line[0] == '#') {
      continue;
    }
    if (!have_magic) {
      std::istringstream m(line);
      std::string magic, version, extra;
      m >> magic >> version;
      if (magic != kConfigMagic) {
        p.fail(line_no, "not a roachlab vision feature file (expected first line '" +
                            std::string(kConfigMagic) + " " + std::to_string(kConfigFormatVersion) +
                            "')");
      }
      if (version != std::to_string(kConfigFormatVersion) || (m >> extra)) {
        p.fail(line_no, "unsupported format version '" + version + "' (this build reads " +
                            std::to_string(kConfigFormatVersion) + ")");
      }
      have_magic = true;
      continue;
    }
    const auto eq = line.find('=');
    if (eq == std::string::npos) {
      p.fail(line_no, "expected 'key = value', got '" + line + "'");
    }
    const std::string key = trim(line.substr(0, eq));
    const std::string value = trim(line.substr(eq + 1));
    if (key.empty()) {
      p.fail(line_no, "empty key");
    }
    if (entries.count(key) != 0) {
      p.fail(line_no, "duplicate key '" + key + "' (first on line " +
                          std::to_string(entries[key].line) + ")");
    }
    entries[key] = Entry{value, line_no, false};
  }
  if (!have_magic) {
    p.fail(0, "empty file: not a roachlab vision feature file");
  }

  VisionSettings c;
  c.extractor = p.require("extractor").value;
  if (c.extractor != "texture" && c.extractor != "cnn") {
    p.fail(entries["extractor"].line,
           "extractor: unknown extractor '" + c.extractor + "' (expected texture or cnn)");
  }
  p.opt_int("texture.width", c.texture.width, 16, 4096);
  p.opt_int("texture.height", c.texture.height, 16, 4096);
  if (c.extractor == "cnn") {
    c.cnn.model_path = p.require("cnn.model").value;
    if (c.cnn.model_path.empty()) {
      p.fail(entries["cnn.model"].line, "'cnn.model' is empty");
    }
    const std::filesystem::path model(c.cnn.model_path);
    if (model.is_relative() && !base_dir.empty()) {
      c.cnn.model_path = (std::filesystem::path(base_dir) / model).lexically_normal().string();
    }
    p.opt_string("cnn.output_layer", c.cnn.output_layer);
    p.opt_int("cnn.input_width", c.cnn.input_width, 1, 4096);
    p.opt_int("cnn.input_height", c.cnn.input_height, 1, 4096);
    p.opt_double("cnn.scale", c.cnn.scale);
    p.opt_rgb("cnn.mean_rgb", c.cnn.mean_rgb);
    p.opt_rgb("cnn.std_rgb", c.cnn.std_rgb);
    p.opt_bool("cnn.swap_rb", c.cnn.swap_rb);
  }
  if (Entry* g = p.find("projection.generator")) {
    if (g->value != kGenerator) {
      p.fail(g->line, "projection.generator '" + g->value + "' is not supported (this build uses " +
                          kGenerator + ")");
    }
  }
  {
    Entry& e = p.require("projection.dim");
    c.projection_dim = static_cast<int>(p.to_int(e, "projection.dim", 1, kMaxProjectionDim));
  }
  {
    Entry& e = p.require("projection.seed");
    c.projection_seed = static_cast<std::uint32_t>(p.to_int(e, "projection.seed", 0, 4294967295LL));
  }
  c.standardise_raw = p.to_bool(p.require("standardise_raw"), "standardise_raw");

  if (Entry* e = p.find("raw_dim")) {
    c.raw_dim = static_cast<int>(p.to_int(*e, "raw_dim", 1, 1 << 24));
    if (c.standardise_raw) {
      c.raw_norm.mean = p.to_floats(p.require("raw_mean"), "raw_mean", c.raw_dim);
      c.raw_norm.stddev = p.to_floats(p.require("raw_std"), "raw_std", c.raw_dim);
    }
    c.projected_norm.mean =
        p.to_floats(p.require("projected_mean"), "projected_mean", c.projection_dim);
    c.projected_norm.stddev =
        p.to_floats(p.require("projected_std"), "projected_std", c.projection_dim);
  }
  for (const auto& [key, entry] : entries) {
    if (!entry.used) {
      std::string hint;
      if (key.rfind("cnn.", 0) == 0 && c.extractor != "cnn") {
        hint = " (cnn.* keys need extractor = cnn)";
      } else if ((key == "raw_mean" || key == "raw_std") && c.raw_dim > 0) {
        hint = " (needs standardise_raw = true)";
      } else if (c.raw_dim == 0 &&
                 (key == "raw_mean" || key == "raw_std" || key.rfind("projected_", 0) == 0)) {
        hint = " (fitted statistics need raw_dim)";
      }
      p.fail(entry.line, "unexpected key '" + key + "'" + hint);
    }
  }
  validate(c, origin);
  return c;
}

void save_config(const VisionSettings& config, const std::string& path) {
  const std::string text = to_text(config);
  std::ofstream out(path, std::ios::binary | std::ios::trunc);
  if (!out) {
    throw ConfigError(path + ": cannot open for writing");
  }
  out << text;
  out.flush();
  if (!out) {
    throw ConfigError(path + ": write failed");
  }
}

VisionSettings load_config(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) {
    throw ConfigError(path + ": cannot open vision feature file");
  }
  std::ostringstream buf;
  buf << in.rdbuf();
  if (in.bad()) {
    throw ConfigError(path + ": read error");
  }
  const std::filesystem::path parent = std::filesystem::path(path).parent_path();
  return parse_config(buf.str(), path, parent.empty() ? "." : parent.string());
}

}  // namespace roachlab::vision
