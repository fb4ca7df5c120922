#include "roachlab/vision/onnx_tensor.hpp"

#include <cstring>
#include <fstream>
#include <iterator>
#include <limits>

namespace roachlab::vision {
namespace {

// TensorProto field numbers (onnx.proto3).
constexpr std::uint32_t kFieldDims = 1;
constexpr std::uint32_t kFieldDataType = 2;
constexpr std::uint32_t kFieldFloatData = 4;
constexpr std::uint32_t kFieldName = 8;
constexpr std::uint32_t kFieldRawData = 9;
constexpr std::uint32_t kFieldDataLocation = 14;
constexpr std::uint64_t kDataTypeFloat = 1;
constexpr std::uint64_t kDataLocationExternal = 1;

enum WireType : std::uint32_t { kVarint = 0, kFixed64 = 1, kLengthDelimited = 2, kFixed32 = 5 };

class Reader {
 public:
  Reader(const std::uint8_t* data, std::size_t size, const std::string& origin)
      : p_(data), end_(data + size), origin_(origin) {}

  bool done() const { return p_ == end_; }

  [[noreturn]] void fail(const std::string& what) const {
    throw TensorError(origin_ + ": malformed TensorProto: " + what);
  }

  std::uint64_t varint() {
    std::uint64_t value = 0;
    for (int shift = 0; shift < 64; shift += 7) {
      if (p_ == end_) {
        fail("truncated varint");
      }
      const std::uint8_t byte = *p_++;
      value |= static_cast<std::uint64_t>(byte & 0x7f) << shift;
      if ((byte & 0x80) == 0) {
        return value;
      }
    }
    fail("varint longer than 10 bytes");
  }

  // Returns [begin, end) of a length-delimited payload and advances past it.
  std::pair<const std::uint8_t*, const std::uint8_t*> bytes() {
    const std::uint64_t len = varint();
    if (len > static_cast<std::uint64_t>(end_ - p_)) {
      fail("length-delimited field runs past the end");
    }
    const std::uint8_t* begin = p_;
    p_ += len;
    return {begin, p_};
  }

  std::uint32_t fixed32() {
    if (end_ - p_ < 4) {
      fail("truncated fixed32");
    }
    const std::uint32_t v =
        static_cast<std::uint32_t>(p_[0]) | (static_cast<std::uint32_t>(p_[1]) << 8) |
        (static_cast<std::uint32_t>(p_[2]) << 16) | (static_cast<std::uint32_t>(p_[3]) << 24);
    p_ += 4;
    return v;
  }

  void skip(std::uint32_t wire_type) {
    switch (wire_type) {
      case kVarint:
        varint();
        return;
      case kFixed64:
        if (end_ - p_ < 8) {
          fail("truncated fixed64");
        }
        p_ += 8;
        return;
      case kLengthDelimited:
        bytes();
        return;
      case kFixed32:
        fixed32();
        return;
      default:
        fail("unsupported wire type " + std::to_string(wire_type));
    }
  }

 private:
  const std::uint8_t* p_;
  const std::uint8_t* end_;
  const std::string& origin_;
};

float float_from_le(const std::uint8_t* b) {
  const std::uint32_t bits =
      static_cast<std::uint32_t>(b[0]) | (static_cast<std::uint32_t>(b[1]) << 8) |
      (static_cast<std::uint32_t>(b[2]) << 16) | (static_cast<std::uint32_t>(b[3]) << 24);
  float f;
  std::memcpy(&f, &bits, sizeof f);
  return f;
}

float float_from_bits(std::uint32_t bits) {
  float f;
  std::memcpy(&f, &bits, sizeof f);
  return f;
}

}  // namespace

std::size_t FloatTensor::element_count() const {
  std::size_t n = 1;
  for (const std::int64_t d : dims) {
    n *= static_cast<std::size_t>(d);
  }
  return n;
}

cv::Mat FloatTensor::to_mat() const {
  if (dims.empty()) {
    return cv::Mat(1, 1, CV_32F, cv::Scalar(values.empty() ? 0.0f : values[0]));
  }
  std::vector<int> sizes;
  sizes.reserve(dims.size());
  for (const std::int64_t d : dims) {
    sizes.push_back(static_cast<int>(d));
  }
  if (sizes.size() == 1) {
    sizes.push_back(1);  // cv::Mat needs at least 2 dims: a column vector.
  }
  cv::Mat m(static_cast<int>(sizes.size()), sizes.data(), CV_32F);
  if (!values.empty()) {
    std::memcpy(m.ptr<float>(), values.data(), values.size() * sizeof(float));
  }
  return m;
}

FloatTensor parse_tensor_proto(const std::uint8_t* data, std::size_t size,
                               const std::string& origin) {
  Reader r(data, size, origin);
  FloatTensor t;
  std::uint64_t data_type = 0;
  bool have_raw = false;
  std::vector<std::uint8_t> raw;
  while (!r.done()) {
    const std::uint64_t key = r.varint();
    const auto field = static_cast<std::uint32_t>(key >> 3);
    const auto wire = static_cast<std::uint32_t>(key & 7);
    if (field == kFieldDims && wire == kVarint) {
      t.dims.push_back(static_cast<std::int64_t>(r.varint()));
    } else if (field == kFieldDims && wire == kLengthDelimited) {
      const auto [b, e] = r.bytes();
      Reader packed(b, static_cast<std::size_t>(e - b), origin);
      while (!packed.done()) {
        t.dims.push_back(static_cast<std::int64_t>(packed.varint()));
      }
    } else if (field == kFieldDataType && wire == kVarint) {
      data_type = r.varint();
    } else if (field == kFieldFloatData && wire == kLengthDelimited) {
      const auto [b, e] = r.bytes();
      if ((e - b) % 4 != 0) {
        r.fail("packed float_data length is not a multiple of 4");
      }
      for (const std::uint8_t* q = b; q < e; q += 4) {
        t.values.push_back(float_from_le(q));
      }
    } else if (field == kFieldFloatData && wire == kFixed32) {
      t.values.push_back(float_from_bits(r.fixed32()));
    } else if (field == kFieldName && wire == kLengthDelimited) {
      const auto [b, e] = r.bytes();
      t.name.assign(b, e);
    } else if (field == kFieldRawData && wire == kLengthDelimited) {
      const auto [b, e] = r.bytes();
      raw.assign(b, e);
      have_raw = true;
    } else if (field == kFieldDataLocation && wire == kVarint) {
      if (r.varint() == kDataLocationExternal) {
        throw TensorError(origin + ": tensor data is stored externally (not supported)");
      }
    } else {
      r.skip(wire);
    }
  }
  if (data_type != kDataTypeFloat) {
    throw TensorError(origin + ": only FLOAT tensors (data_type 1) are supported, got data_type " +
                      std::to_string(data_type));
  }
  for (const std::int64_t d : t.dims) {
    if (d < 0 || d > std::numeric_limits<int>::max()) {
      throw TensorError(origin + ": invalid dimension " + std::to_string(d));
    }
  }
  if (have_raw) {
    if (!t.values.empty()) {
      throw TensorError(origin + ": tensor has both raw_data and float_data");
    }
    if (raw.size() % 4 != 0) {
      throw TensorError(origin + ": raw_data length " + std::to_string(raw.size()) +
                        " is not a multiple of 4");
    }
    t.values.resize(raw.size() / 4);
    for (std::size_t i = 0; i < t.values.size(); ++i) {
      t.values[i] = float_from_le(raw.data() + 4 * i);
    }
  }
  if (t.values.size() != t.element_count()) {
    throw TensorError(origin + ": " + std::to_string(t.values.size()) + " values for dims with " +
                      std::to_string(t.element_count()) + " elements");
  }
  return t;
}

FloatTensor read_tensor_proto(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) {
    throw TensorError(path + ": cannot open tensor file");
  }
  const std::vector<std::uint8_t> bytes((std::istreambuf_iterator<char>(in)),
                                        std::istreambuf_iterator<char>());
  if (in.bad()) {
    throw TensorError(path + ": read error");
  }
  return parse_tensor_proto(bytes.data(), bytes.size(), path);
}

}  // namespace roachlab::vision
