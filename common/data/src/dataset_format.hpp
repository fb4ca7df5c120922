// Internals of the data set files, shared by dataset_files.cpp, dataset_writer.cpp and
// dataset.cpp (not installed): the NPY row layout and header (npy_format.cpp), durable writes
// (durable_files.cpp), meta.json (dataset_meta.cpp) and the checks of steps.npy against it
// (dataset_files.cpp).
#pragma once

#include <cstddef>
#include <cstdint>
#include <filesystem>
#include <string>
#include <utility>
#include <vector>

#include "roachlab/data/dataset.hpp"

namespace roachlab::data::detail {

namespace fs = std::filesystem;
using Reason = DatasetError::Reason;

// ---- NPY layout and header (npy_format.cpp)
struct Field {
  std::string name;
  std::string descr;  // numpy type string
  std::size_t size;
};

std::vector<Field> fields_for(int feature_dim);
std::size_t row_size(int feature_dim);
void encode_row(std::uint8_t* out, double t, std::int32_t rollout, std::int32_t step,
                std::int32_t terrain, const state::State& s, const state::Action& a,
                const float* features, int feature_dim);
std::size_t header_total(const std::vector<Field>& fields);
std::vector<std::uint8_t> make_header(const std::vector<Field>& fields, std::uint64_t rows);

struct NpyHeader {
  std::size_t total = 0;  // bytes before the data
  std::uint64_t rows = 0;
  std::vector<std::pair<std::string, std::string>> fields;
};

// Parses the header at the start of `bytes` (at least the first 12 bytes must be present).
NpyHeader parse_header(const std::vector<std::uint8_t>& bytes, const fs::path& file);
void check_fields(const NpyHeader& h, const std::vector<Field>& expected, const fs::path& file);

// ---- durable files (durable_files.cpp)
std::string errno_text();
std::vector<std::uint8_t> read_file(const fs::path& path);
void write_all(int fd, const void* data, std::size_t n, std::uint64_t offset, const fs::path& path);
void sync_fd(int fd, const fs::path& path);
void sync_dir(const fs::path& dir);
void write_atomic(const fs::path& dir, const std::string& name, const std::string& text, bool sync);

// ---- meta.json (dataset_meta.cpp)
std::string meta_text(const DatasetInfo& info, std::uint64_t rows, std::uint64_t rollouts);
struct Meta {
  DatasetInfo info;
  std::uint64_t rows = 0;
  std::uint64_t rollouts = 0;
};
Meta read_meta(const fs::path& dir);

// ---- steps.npy against its data set (dataset_files.cpp)
void check_rows_grouped(const Dataset& ds, const fs::path& file);
std::uint64_t distinct_rollouts(const Dataset& ds);
// Opens steps.npy, parses and checks its header against `info`; returns the header.
NpyHeader read_steps_header(const fs::path& file, const DatasetInfo& info,
                            std::uint64_t* file_size);
// steps.npy's header and sizes; throws kTruncated (with `consequence` appended) when the file is
// shorter than the rows its header announces.
struct StepsLayout {
  NpyHeader h;
  std::uint64_t size = 0;      // bytes on disk
  std::size_t rs = 0;          // bytes per row
  std::uint64_t expected = 0;  // header + announced rows
};
StepsLayout steps_layout(const fs::path& file, const DatasetInfo& info,
                         const std::string& consequence);

}  // namespace roachlab::data::detail
