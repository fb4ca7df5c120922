#include "roachlab/learning/model_io.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <cstring>
#include <fstream>
#include <limits>
#include <string>

namespace roachlab::learning {

ModelFormatError::ModelFormatError(Reason reason, const std::string& message)
    : std::runtime_error("model file: " + message), reason_(reason), detail_(message) {}

namespace {

using Reason = ModelFormatError::Reason;
constexpr std::size_t kHeaderBytes = 24;
constexpr std::size_t kChecksumBytes = 4;
constexpr std::uint32_t kMaxDim = 1u << 20;  // sanity bound on any stored dimension

std::array<std::uint32_t, 256> make_crc_table() {
  std::array<std::uint32_t, 256> t{};
  for (std::uint32_t i = 0; i < 256; ++i) {
    std::uint32_t c = i;
    for (int k = 0; k < 8; ++k)
      c = (c & 1u) ? (0xEDB88320u ^ (c >> 1)) : (c >> 1);
    t[i] = c;
  }
  return t;
}

class Writer {
 public:
  void u32(std::uint32_t v) {
    for (int i = 0; i < 4; ++i)
      bytes.push_back(static_cast<std::uint8_t>(v >> (8 * i)));
  }
  void u64(std::uint64_t v) {
    for (int i = 0; i < 8; ++i)
      bytes.push_back(static_cast<std::uint8_t>(v >> (8 * i)));
  }
  void i32(std::int32_t v) { u32(static_cast<std::uint32_t>(v)); }
  void f32(float f) {
    std::uint32_t v;
    std::memcpy(&v, &f, 4);
    u32(v);
  }
  void floats(const float* p, Eigen::Index n) {
    for (Eigen::Index i = 0; i < n; ++i)
      f32(p[i]);
  }
  std::vector<std::uint8_t> bytes;
};

class Reader {
 public:
  Reader(const std::uint8_t* p, std::size_t n) : p_(p), n_(n) {}
  void need(std::size_t k, const char* what) const {
    if (n_ - pos_ < k) {
      throw ModelFormatError(Reason::kMalformed, std::string("payload ends inside ") + what);
    }
  }
  std::uint32_t u32(const char* what) {
    need(4, what);
    std::uint32_t v = 0;
    for (int i = 0; i < 4; ++i)
      v |= static_cast<std::uint32_t>(p_[pos_ + i]) << (8 * i);
    pos_ += 4;
    return v;
  }
  std::uint32_t dim(const char* what) {
    const std::uint32_t v = u32(what);
    if (v > kMaxDim) {
      throw ModelFormatError(Reason::kMalformed,
                             std::string(what) + " = " + std::to_string(v) + " is implausible");
    }
    return v;
  }
  void floats(float* out, std::size_t n, const char* what) {
    need(n * 4, what);
    for (std::size_t i = 0; i < n; ++i) {
      std::uint32_t v = 0;
      for (int b = 0; b < 4; ++b)
        v |= static_cast<std::uint32_t>(p_[pos_ + b]) << (8 * b);
      std::memcpy(out + i, &v, 4);
      pos_ += 4;
    }
  }
  bool done() const { return pos_ == n_; }

 private:
  const std::uint8_t* p_;
  std::size_t n_;
  std::size_t pos_ = 0;
};

std::uint32_t read_u32(const std::uint8_t* p) {
  std::uint32_t v = 0;
  for (int i = 0; i < 4; ++i)
    v |= static_cast<std::uint32_t>(p[i]) << (8 * i);
  return v;
}

Normalizer read_normalizer(Reader& r, const char* which, int expected_dim) {
  const std::uint32_t dim = r.dim(which);
  if (static_cast<int>(dim) != expected_dim) {
    throw ModelFormatError(Reason::kMalformed, std::string(which) + " has dimension " +
                                                   std::to_string(dim) + ", the architecture " +
                                                   "needs " + std::to_string(expected_dim));
  }
  Vector mean(dim), stddev(dim);
  r.floats(mean.data(), dim, which);
  r.floats(stddev.data(), dim, which);
  try {
    return Normalizer(std::move(mean), std::move(stddev));
  } catch (const std::invalid_argument& e) {
    throw ModelFormatError(Reason::kMalformed, std::string(which) + ": " + e.what());
  }
}

void write_normalizer(Writer& w, const Normalizer& n) {
  w.u32(static_cast<std::uint32_t>(n.dim()));
  w.floats(n.mean().data(), n.dim());
  w.floats(n.stddev().data(), n.dim());
}

}  // namespace

std::uint32_t crc32(const std::uint8_t* data, std::size_t size) {
  static const std::array<std::uint32_t, 256> table = make_crc_table();
  std::uint32_t c = 0xFFFFFFFFu;
  for (std::size_t i = 0; i < size; ++i)
    c = table[(c ^ data[i]) & 0xFFu] ^ (c >> 8);
  return c ^ 0xFFFFFFFFu;
}

std::vector<std::uint8_t> model_to_bytes(const DynamicsModel& model) {
  Writer payload;
  const StateLayout& l = model.layout();
  payload.u32(static_cast<std::uint32_t>(l.state_dim));
  payload.u32(static_cast<std::uint32_t>(l.skipped_leading));
  payload.u32(static_cast<std::uint32_t>(l.action_dim));
  payload.u32(static_cast<std::uint32_t>(model.conditioning_dim()));
  const std::uint32_t version = l.frame == Frame::kWorld ? 1 : 2;
  if (version >= 2)
    payload.u32(static_cast<std::uint32_t>(l.frame));
  const auto arch = model.architecture();
  payload.u32(static_cast<std::uint32_t>(arch.size()));
  for (auto a : arch)
    payload.i32(a);
  write_normalizer(payload, model.input_normalizer());
  write_normalizer(payload, model.output_normalizer());
  payload.u32(static_cast<std::uint32_t>(model.layers().size()));
  for (const auto& layer : model.layers()) {
    payload.u32(static_cast<std::uint32_t>(layer.weight.rows()));
    payload.u32(static_cast<std::uint32_t>(layer.weight.cols()));
    payload.floats(layer.weight.data(), layer.weight.size());
    payload.floats(layer.bias.data(), layer.bias.size());
  }

  Writer out;
  out.bytes.insert(out.bytes.end(), kMagic, kMagic + 8);
  out.u32(version);
  out.u32(static_cast<std::uint32_t>(model.kind()));
  out.u64(payload.bytes.size());
  out.bytes.insert(out.bytes.end(), payload.bytes.begin(), payload.bytes.end());
  out.u32(crc32(out.bytes.data(), out.bytes.size()));
  return std::move(out.bytes);
}

std::unique_ptr<DynamicsModel> model_from_bytes(const std::uint8_t* data, std::size_t size) {
  if (size < kHeaderBytes) {
    throw ModelFormatError(Reason::kTruncated, "truncated: " + std::to_string(size) +
                                                   " bytes, the header alone is " +
                                                   std::to_string(kHeaderBytes));
  }
  if (std::memcmp(data, kMagic, 8) != 0) {
    throw ModelFormatError(Reason::kBadMagic, "bad magic: not a roachlab dynamics model file");
  }
  const std::uint32_t version = read_u32(data + 8);
  if (version < 1 || version > kFormatVersion) {
    throw ModelFormatError(Reason::kUnsupportedVersion, "unsupported format version " +
                                                            std::to_string(version) +
                                                            " (this build reads versions 1 to " +
                                                            std::to_string(kFormatVersion) + ")");
  }
  const std::uint32_t kind_raw = read_u32(data + 12);
  std::uint64_t payload = 0;
  for (int i = 0; i < 8; ++i)
    payload |= static_cast<std::uint64_t>(data[16 + i]) << (8 * i);
  const std::uint64_t available = size - kHeaderBytes;
  if (payload > available || available - payload < kChecksumBytes) {
    throw ModelFormatError(Reason::kTruncated,
                           "truncated: header announces " + std::to_string(payload) +
                               " payload bytes + 4 checksum bytes, only " +
                               std::to_string(available) + " follow the header");
  }
  if (available - payload > kChecksumBytes) {
    throw ModelFormatError(Reason::kMalformed,
                           std::to_string(available - payload - kChecksumBytes) +
                               " unexpected trailing bytes after the checksum");
  }
  const std::size_t body = kHeaderBytes + static_cast<std::size_t>(payload);
  const std::uint32_t stored = read_u32(data + body);
  const std::uint32_t actual = crc32(data, body);
  if (stored != actual) {
    throw ModelFormatError(Reason::kChecksumMismatch,
                           "checksum mismatch (stored CRC-32 " + std::to_string(stored) +
                               ", computed " + std::to_string(actual) + "): the file is corrupted");
  }
  if (kind_raw < 1 || kind_raw > 3) {
    throw ModelFormatError(Reason::kUnknownKind, "unknown model kind " + std::to_string(kind_raw));
  }
  const auto kind = static_cast<ModelKind>(kind_raw);

  Reader r(data + kHeaderBytes, static_cast<std::size_t>(payload));
  StateLayout layout;
  layout.state_dim = static_cast<int>(r.dim("state_dim"));
  layout.skipped_leading = static_cast<int>(r.dim("skipped_leading"));
  layout.action_dim = static_cast<int>(r.dim("action_dim"));
  const int cond_dim = static_cast<int>(r.dim("conditioning_dim"));
  if (version >= 2) {
    const std::uint32_t frame = r.dim("frame");
    if (frame > static_cast<std::uint32_t>(Frame::kHeading))
      throw ModelFormatError(Reason::kMalformed, "unknown model frame " + std::to_string(frame));
    layout.frame = static_cast<Frame>(frame);
  }
  const std::uint32_t n_arch = r.dim("architecture length");
  std::vector<int> arch(n_arch);
  for (auto& a : arch)
    a = static_cast<int>(r.dim("architecture entry"));

  // Bound the parameter count by the payload before allocating anything.
  {
    std::uint64_t params = 0;
    auto add = [&params](std::uint64_t in, std::uint64_t out) { params += in * out + out; };
    const std::uint64_t in_dim = static_cast<std::uint64_t>(layout.state_dim) -
                                 std::min<std::uint64_t>(layout.skipped_leading, layout.state_dim) +
                                 layout.action_dim;
    if (kind == ModelKind::kPlain) {
      std::uint64_t in = in_dim;
      for (int h : arch) {
        add(in, static_cast<std::uint64_t>(h));
        in = static_cast<std::uint64_t>(h);
      }
      add(in, static_cast<std::uint64_t>(layout.state_dim));
    } else if (arch.size() >= 3) {
      add(in_dim, static_cast<std::uint64_t>(arch[0]));
      std::uint64_t in = static_cast<std::uint64_t>(cond_dim);
      for (std::size_t i = 3; i < arch.size(); ++i) {
        add(in, static_cast<std::uint64_t>(arch[i]));
        in = static_cast<std::uint64_t>(arch[i]);
      }
      add(in, static_cast<std::uint64_t>(arch[1]));
      add(static_cast<std::uint64_t>(arch[0]) * static_cast<std::uint64_t>(arch[1]),
          static_cast<std::uint64_t>(arch[2]));
      add(static_cast<std::uint64_t>(arch[2]), static_cast<std::uint64_t>(layout.state_dim));
    }
    if (params * 4 > payload) {
      throw ModelFormatError(Reason::kMalformed,
                             "architecture (" + std::to_string(params) +
                                 " parameters) larger than the payload that should hold it");
    }
  }

  std::unique_ptr<DynamicsModel> model;
  try {
    if (kind == ModelKind::kPlain) {
      if (cond_dim != 0) {
        throw ModelFormatError(Reason::kMalformed, "plain model with conditioning_dim != 0");
      }
      PlainModelSettings s;
      s.layout = layout;
      s.hidden = arch;
      model = std::make_unique<PlainModel>(s);
    } else {
      if (arch.size() < 3) {
        throw ModelFormatError(Reason::kMalformed,
                               "conditioned model needs >= 3 architecture "
                               "entries, got " +
                                   std::to_string(arch.size()));
      }
      ConditionedModelSettings s;
      s.layout = layout;
      s.conditioning_dim = cond_dim;
      s.state_hidden = arch[0];
      s.conditioning_out = arch[1];
      s.fused_hidden = arch[2];
      s.conditioning_hidden.assign(arch.begin() + 3, arch.end());
      if (kind == ModelKind::kImageConditioned) {
        ImageModelSettings is;
        static_cast<ConditionedModelSettings&>(is) = s;
        model = std::make_unique<ImageConditionedModel>(is);
      } else {
        OneHotModelSettings os;
        static_cast<ConditionedModelSettings&>(os) = s;
        model = std::make_unique<OneHotConditionedModel>(os);
      }
    }
  } catch (const std::invalid_argument& e) {
    throw ModelFormatError(Reason::kMalformed, std::string("invalid architecture: ") + e.what());
  }
  Normalizer in = read_normalizer(r, "input normaliser", model->input_dim());
  Normalizer out = read_normalizer(r, "output normaliser", model->output_dim());
  model->set_normalizers(std::move(in), std::move(out));

  const std::uint32_t n_layers = r.dim("layer count");
  auto& layers = model->layers();
  if (n_layers != layers.size()) {
    throw ModelFormatError(Reason::kMalformed, "file has " + std::to_string(n_layers) +
                                                   " layers, the architecture has " +
                                                   std::to_string(layers.size()));
  }
  for (std::size_t i = 0; i < layers.size(); ++i) {
    const std::uint32_t rows = r.dim("layer rows");
    const std::uint32_t cols = r.dim("layer cols");
    if (rows != layers[i].weight.rows() || cols != layers[i].weight.cols()) {
      throw ModelFormatError(Reason::kMalformed,
                             "layer " + std::to_string(i) + " is " + std::to_string(rows) + "x" +
                                 std::to_string(cols) + ", the architecture needs " +
                                 std::to_string(layers[i].weight.rows()) + "x" +
                                 std::to_string(layers[i].weight.cols()));
    }
    r.floats(layers[i].weight.data(), static_cast<std::size_t>(layers[i].weight.size()),
             "layer weights");
    r.floats(layers[i].bias.data(), static_cast<std::size_t>(layers[i].bias.size()), "layer bias");
    if (!layers[i].weight.allFinite() || !layers[i].bias.allFinite()) {
      throw ModelFormatError(Reason::kMalformed,
                             "layer " + std::to_string(i) + " holds non-finite values");
    }
  }
  if (!r.done()) {
    throw ModelFormatError(Reason::kMalformed, "payload has unread bytes after the last layer");
  }
  return model;
}

std::unique_ptr<DynamicsModel> model_from_bytes(const std::vector<std::uint8_t>& bytes) {
  return model_from_bytes(bytes.data(), bytes.size());
}

std::vector<std::uint8_t> read_model_file(const std::filesystem::path& path) {
  std::ifstream f(path, std::ios::binary);
  if (!f) {
    throw ModelFormatError(Reason::kIo, "cannot open " + path.string() + " for reading");
  }
  std::vector<std::uint8_t> bytes((std::istreambuf_iterator<char>(f)),
                                  std::istreambuf_iterator<char>());
  if (f.bad()) {
    throw ModelFormatError(Reason::kIo, "error reading " + path.string());
  }
  return bytes;
}

void write_model_file(const std::filesystem::path& path, const std::vector<std::uint8_t>& bytes) {
  // A temporary beside the target, then a rename: a crash or a full disk never leaves a half
  // written model where a good one was. A target that exists and is not a regular file
  // (/dev/null, a FIFO) is written in place: renaming over it would replace the device.
  std::error_code type_ec;
  const auto type = std::filesystem::status(path, type_ec).type();
  const bool in_place =
      type != std::filesystem::file_type::not_found && type != std::filesystem::file_type::regular;
  std::filesystem::path tmp = path;
  if (!in_place)
    tmp += ".tmp";
  {
    std::ofstream f(tmp, std::ios::binary | std::ios::trunc);
    if (!f) {
      throw ModelFormatError(Reason::kIo, "cannot open " + tmp.string() + " for writing");
    }
    f.write(reinterpret_cast<const char*>(bytes.data()),
            static_cast<std::streamsize>(bytes.size()));
    f.flush();
    if (!f) {
      f.close();
      std::error_code ignored;
      if (!in_place)
        std::filesystem::remove(tmp, ignored);
      throw ModelFormatError(Reason::kIo, "error writing " + tmp.string());
    }
  }
  if (in_place)
    return;
  std::error_code ec;
  std::filesystem::rename(tmp, path, ec);
  if (ec) {
    std::error_code ignored;
    std::filesystem::remove(tmp, ignored);
    throw ModelFormatError(Reason::kIo, "cannot rename " + tmp.string() + " to " + path.string() +
                                            ": " + ec.message());
  }
}

void save_model(const DynamicsModel& model, const std::filesystem::path& path) {
  write_model_file(path, model_to_bytes(model));
}

std::unique_ptr<DynamicsModel> load_model(const std::filesystem::path& path) {
  const auto bytes = read_model_file(path);
  try {
    return model_from_bytes(bytes.data(), bytes.size());
  } catch (const ModelFormatError& e) {
    throw ModelFormatError(e.reason(), path.string() + ": " + e.detail());
  }
}

}  // namespace roachlab::learning
