// Model file format (all integers and floats little-endian):
//
//   offset  size  field
//   0       8     magic "RLDYNMDL"
//   8       4     u32 format version: 1, or 2 for a model whose frame is not the world's
//   12      4     u32 model kind (ModelKind)
//   16      8     u64 payload size P in bytes
//   24      P     payload:
//                   u32 state_dim, u32 skipped_leading, u32 action_dim, u32 conditioning_dim
//                   (version 2 only) u32 frame (Frame: 0 world, 1 heading)
//                   u32 n, i32 architecture[n]          (DynamicsModel::architecture())
//                   input normaliser:  u32 dim, f32 mean[dim], f32 stddev[dim]
//                   output normaliser: u32 dim, f32 mean[dim], f32 stddev[dim]
//                   u32 layer count L, then per layer:
//                     u32 rows, u32 cols, f32 weight[rows * cols] (column-major), f32 bias[rows]
//   24 + P  4     u32 CRC-32 (IEEE 802.3, as zlib) of bytes [0, 24 + P)
//
// Architecture integers: plain = hidden widths; conditioned = state_hidden, conditioning_out,
// fused_hidden, then the conditioning hidden widths.
#pragma once

#include <cstddef>
#include <cstdint>
#include <filesystem>
#include <memory>
#include <stdexcept>
#include <string>
#include <vector>

#include "roachlab/learning/model.hpp"

namespace roachlab::learning {

// The newest version this build reads and writes; it writes version 1 (the same bytes as before
// the frame existed) for world-frame models, so older builds read them.
inline constexpr std::uint32_t kFormatVersion = 2;
inline constexpr char kMagic[8] = {'R', 'L', 'D', 'Y', 'N', 'M', 'D', 'L'};

class ModelFormatError : public std::runtime_error {
 public:
  enum class Reason {
    kIo,                  // the file could not be opened / read / written
    kTruncated,           // fewer bytes than the header or the payload announce
    kBadMagic,            // not a roachlab model file
    kUnsupportedVersion,  // format version this build does not read
    kChecksumMismatch,    // CRC-32 differs: the file is corrupted
    kUnknownKind,         // kind field holds no known ModelKind
    kWrongKind,           // a typed load found another kind of model
    kMalformed,           // checksum fine but the content is inconsistent
  };
  ModelFormatError(Reason reason, const std::string& message);
  Reason reason() const { return reason_; }
  // The message without the "model file: " prefix of what().
  const std::string& detail() const { return detail_; }

 private:
  Reason reason_;
  std::string detail_;
};

// CRC-32 (reflected polynomial 0xEDB88320, init and final xor 0xFFFFFFFF).
std::uint32_t crc32(const std::uint8_t* data, std::size_t size);

std::vector<std::uint8_t> model_to_bytes(const DynamicsModel& model);
// Any kind; throws ModelFormatError.
std::unique_ptr<DynamicsModel> model_from_bytes(const std::uint8_t* data, std::size_t size);
std::unique_ptr<DynamicsModel> model_from_bytes(const std::vector<std::uint8_t>& bytes);

void save_model(const DynamicsModel& model, const std::filesystem::path& path);
std::unique_ptr<DynamicsModel> load_model(const std::filesystem::path& path);

// Writes `bytes` to a temporary beside `path`, then renames it over `path`; throws
// ModelFormatError(kIo) naming the path.
void write_model_file(const std::filesystem::path& path, const std::vector<std::uint8_t>& bytes);

// Whole file as bytes; throws ModelFormatError(kIo) naming the path.
std::vector<std::uint8_t> read_model_file(const std::filesystem::path& path);

}  // namespace roachlab::learning
