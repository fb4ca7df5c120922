// Minimal reader for ONNX TensorProto files (the test_data_set_*/input_N.pb and output_N.pb files
// that ONNX test suites ship). Parses the protobuf wire format directly: no protobuf dependency.
//
// Supported: FLOAT tensors (data_type 1) with the values in raw_data (little-endian) or in
// float_data (packed or unpacked); dims packed or unpacked. Anything else (other element types,
// external data, malformed wire data, element count != product of dims) is a TensorError that
// names the file.
#pragma once

#include <cstddef>
#include <cstdint>
#include <opencv2/core.hpp>
#include <stdexcept>
#include <string>
#include <vector>

namespace roachlab::vision {

class TensorError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

struct FloatTensor {
  std::string name;                // TensorProto.name (may be empty)
  std::vector<std::int64_t> dims;  // TensorProto.dims (empty = scalar)
  std::vector<float> values;       // row-major, product(dims) values

  std::size_t element_count() const;
  // An N-dimensional CV_32F Mat (a copy) with these dims; a scalar becomes a 1x1 Mat.
  cv::Mat to_mat() const;
};

// Parses one serialized TensorProto. `origin` is used only in error messages.
FloatTensor parse_tensor_proto(const std::uint8_t* data, std::size_t size,
                               const std::string& origin = "<buffer>");

// Reads and parses the TensorProto file at `path`.
FloatTensor read_tensor_proto(const std::string& path);

}  // namespace roachlab::vision
