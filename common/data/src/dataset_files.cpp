// Whole data sets on disk: write_dataset, load_dataset, recover_dataset, and the checks of
// steps.npy against meta.json.
#include <fcntl.h>
#include <sys/stat.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <climits>
#include <cmath>
#include <cstdlib>
#include <cstring>
#include <fstream>
#include <limits>
#include <set>
#include <sstream>
#include <unordered_set>

#include "dataset_format.hpp"

namespace roachlab::data::detail {

void check_rows_grouped(const Dataset& ds, const fs::path& file) {
  std::unordered_set<std::int32_t> seen;
  for (std::size_t i = 0; i < ds.size(); ++i) {
    const bool new_block = i == 0 || ds.rollout[i] != ds.rollout[i - 1];
    if (new_block) {
      if (!seen.insert(ds.rollout[i]).second)
        throw DatasetError(Reason::kBadValue, file,
                           "row " + std::to_string(i) + ": rollout " +
                               std::to_string(ds.rollout[i]) +
                               " appears in two separate blocks (rows must be grouped by rollout)");
    } else if (ds.step[i] <= ds.step[i - 1]) {
      throw DatasetError(Reason::kBadValue, file,
                         "row " + std::to_string(i) + ": step " + std::to_string(ds.step[i]) +
                             " does not follow step " + std::to_string(ds.step[i - 1]) +
                             " of rollout " + std::to_string(ds.rollout[i]));
    }
    const auto n_terrains = static_cast<std::int32_t>(ds.info.terrain_names.size());
    if (ds.terrain[i] < kUnknownTerrain || ds.terrain[i] >= n_terrains)
      throw DatasetError(Reason::kBadValue, file,
                         "row " + std::to_string(i) + ": terrain label " +
                             std::to_string(ds.terrain[i]) + " outside [-1, " +
                             std::to_string(n_terrains) + ")");
  }
}

std::uint64_t distinct_rollouts(const Dataset& ds) {
  std::uint64_t n = 0;
  for (std::size_t i = 0; i < ds.size(); ++i)
    n += (i == 0 || ds.rollout[i] != ds.rollout[i - 1]) ? 1 : 0;
  return n;
}

// Opens steps.npy, parses and checks its header against `info`; returns the header.
NpyHeader read_steps_header(const fs::path& file, const DatasetInfo& info,
                            std::uint64_t* file_size) {
  std::error_code ec;
  const std::uintmax_t size = fs::file_size(file, ec);
  if (ec)
    throw DatasetError(Reason::kIo, file, "cannot open (" + ec.message() + ")");
  *file_size = size;
  std::ifstream in(file, std::ios::binary);
  if (!in)
    throw DatasetError(Reason::kIo, file, "cannot open");
  std::vector<std::uint8_t> head(
      static_cast<std::size_t>(std::min<std::uintmax_t>(size, 65536 + 12)));
  if (!head.empty())
    in.read(reinterpret_cast<char*>(head.data()), static_cast<std::streamsize>(head.size()));
  if (head.size() < 10)
    throw DatasetError(Reason::kTruncated, file,
                       "only " + std::to_string(size) + " bytes: shorter than an NPY header");
  NpyHeader h = parse_header(head, file);
  check_fields(h, fields_for(info.feature_dim), file);
  return h;
}

StepsLayout steps_layout(const fs::path& file, const DatasetInfo& info,
                         const std::string& consequence) {
  StepsLayout l;
  l.h = read_steps_header(file, info, &l.size);
  l.rs = row_size(info.feature_dim);
  l.expected = l.h.total + l.h.rows * l.rs;
  if (l.size < l.expected)
    throw DatasetError(Reason::kTruncated, file,
                       "truncated: the header announces " + std::to_string(l.h.rows) + " rows (" +
                           std::to_string(l.expected) + " bytes) but the file has " +
                           std::to_string(l.size) + " bytes" + consequence);
  return l;
}

}  // namespace roachlab::data::detail

namespace roachlab::data {
using namespace detail;

void write_dataset(const fs::path& dir, const Dataset& ds) {
  const DatasetInfo& info = ds.info;
  if (info.feature_dim < 0 || info.feature_dim > kMaxFeatureDim)
    throw std::invalid_argument("write_dataset: feature_dim outside [0, kMaxFeatureDim]");
  if (ds.features.size() != ds.size() * static_cast<std::size_t>(info.feature_dim))
    throw std::invalid_argument("write_dataset: features.size() != rows * feature_dim");
  check_rows_grouped(ds, dir / kStepsFileName);
  std::error_code ec;
  fs::create_directories(dir, ec);
  if (ec)
    throw DatasetError(Reason::kIo, dir, "cannot create directory (" + ec.message() + ")");
  const std::vector<Field> fields = fields_for(info.feature_dim);
  const std::size_t rs = row_size(info.feature_dim);
  std::vector<std::uint8_t> bytes = make_header(fields, ds.size());
  const std::size_t header = bytes.size();
  bytes.resize(header + rs * ds.size());
  for (std::size_t i = 0; i < ds.size(); ++i)
    encode_row(bytes.data() + header + i * rs, ds.t[i], ds.rollout[i], ds.step[i], ds.terrain[i],
               ds.states[i], ds.actions[i], ds.features_of(i), info.feature_dim);
  write_atomic(dir, kStepsFileName, std::string(bytes.begin(), bytes.end()), true);
  write_atomic(dir, kMetaFileName, meta_text(info, ds.size(), distinct_rollouts(ds)), true);
}

Dataset load_dataset(const fs::path& dir) {
  Meta meta = read_meta(dir);
  const fs::path file = dir / kStepsFileName;
  const auto [h, size, rs, expected] = steps_layout(file, meta.info, "");
  if (size > expected)
    throw DatasetError(Reason::kTrailingBytes, file,
                       std::to_string(size - expected) + " bytes after the " +
                           std::to_string(h.rows) +
                           " rows the header announces (an interrupted write?); "
                           "recover_dataset() drops them");
  if (meta.rows != h.rows)
    throw DatasetError(Reason::kCountMismatch, dir / kMetaFileName,
                       "announces " + std::to_string(meta.rows) + " rows but steps.npy holds " +
                           std::to_string(h.rows) +
                           " (the recorder stopped between two commits?); recover_dataset() "
                           "rewrites the counts");
  const std::vector<std::uint8_t> bytes = read_file(file);
  if (bytes.size() != expected)
    throw DatasetError(Reason::kIo, file, "changed while being read");
  Dataset ds;
  ds.info = meta.info;
  ds.reserve(h.rows);
  const int fd = meta.info.feature_dim;
  std::vector<float> f(static_cast<std::size_t>(fd));
  for (std::uint64_t r = 0; r < h.rows; ++r) {
    const std::uint8_t* p = bytes.data() + h.total + r * rs;
    double t;
    std::int32_t rollout, step, terrain;
    state::State s;
    state::Action a;
    std::memcpy(&t, p, 8);
    std::memcpy(&rollout, p + 8, 4);
    std::memcpy(&step, p + 12, 4);
    std::memcpy(&terrain, p + 16, 4);
    std::memcpy(s.data(), p + 20, 8 * state::kStateDim);
    std::memcpy(a.data(), p + 20 + 8 * state::kStateDim, 8 * state::kActionDim);
    if (fd > 0)
      std::memcpy(f.data(), p + 20 + 8 * (state::kStateDim + state::kActionDim),
                  4 * static_cast<std::size_t>(fd));
    ds.t.push_back(t);
    ds.rollout.push_back(rollout);
    ds.step.push_back(step);
    ds.terrain.push_back(terrain);
    ds.states.push_back(s);
    ds.actions.push_back(a);
    ds.features.insert(ds.features.end(), f.begin(), f.end());
  }
  check_rows_grouped(ds, file);
  const std::uint64_t n_rollouts = distinct_rollouts(ds);
  if (n_rollouts != meta.rollouts)
    throw DatasetError(Reason::kCountMismatch, dir / kMetaFileName,
                       "announces " + std::to_string(meta.rollouts) +
                           " rollouts but steps.npy holds " + std::to_string(n_rollouts));
  return ds;
}

RecoveryReport recover_dataset(const fs::path& dir) {
  const Meta meta = read_meta(dir);
  const fs::path file = dir / kStepsFileName;
  const auto [h, size, rs, expected] = steps_layout(file, meta.info, "; committed rows are lost");
  RecoveryReport report;
  report.rows = h.rows;
  if (size > expected) {
    if (::truncate(file.c_str(), static_cast<off_t>(expected)) != 0)
      throw DatasetError(Reason::kIo, file, "cannot truncate (" + errno_text() + ")");
    report.dropped_bytes = size - expected;
  }
  // Count the committed rollouts from the rollout column.
  const std::vector<std::uint8_t> bytes = read_file(file);
  std::uint64_t rollouts = 0;
  std::int32_t previous = 0;
  for (std::uint64_t r = 0; r < h.rows; ++r) {
    std::int32_t id;
    std::memcpy(&id, bytes.data() + h.total + r * rs + 8, 4);
    rollouts += (r == 0 || id != previous) ? 1 : 0;
    previous = id;
  }
  if (meta.rows != h.rows || meta.rollouts != rollouts) {
    write_atomic(dir, kMetaFileName, meta_text(meta.info, h.rows, rollouts), true);
    report.meta_rewritten = true;
  }
  return report;
}

}  // namespace roachlab::data
