// DatasetWriter: the live recorder's rollout-by-rollout writer (commit, rollback, append).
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

namespace roachlab::data {
namespace fs = std::filesystem;
using namespace detail;

// ---- DatasetWriter --------------------------------------------------------------------------

struct DatasetWriter::Impl {
  fs::path dir;
  fs::path file;
  DatasetInfo info;
  WriterSettings options;
  int fd = -1;
  std::vector<Field> fields;
  std::size_t row_bytes = 0;
  std::uint64_t rows = 0;
  std::uint64_t rollouts = 0;
  std::unordered_set<std::int32_t> ids;
  // The open rollout.
  bool open = false;
  std::int32_t id = 0;
  std::string name;
  std::int32_t last_step = 0;
  std::vector<std::uint8_t> pending;

  ~Impl() {
    if (fd >= 0)
      ::close(fd);
  }
  std::uint64_t header_bytes() const { return header_total(fields); }
};

DatasetWriter::DatasetWriter(std::unique_ptr<Impl> impl) : impl_(std::move(impl)) {}
DatasetWriter::DatasetWriter(DatasetWriter&&) noexcept = default;
DatasetWriter& DatasetWriter::operator=(DatasetWriter&&) noexcept = default;
DatasetWriter::~DatasetWriter() = default;

DatasetWriter DatasetWriter::create(const fs::path& dir, const DatasetInfo& info,
                                    WriterSettings options) {
  if (info.feature_dim < 0 || info.feature_dim > kMaxFeatureDim)
    throw std::invalid_argument("DatasetWriter: feature_dim outside [0, kMaxFeatureDim]");
  std::error_code ec;
  fs::create_directories(dir, ec);
  if (ec)
    throw DatasetError(Reason::kIo, dir, "cannot create directory (" + ec.message() + ")");
  if (fs::exists(dir / kMetaFileName) || fs::exists(dir / kStepsFileName))
    throw DatasetError(Reason::kIo, dir,
                       "already holds a data set (use DatasetWriter::append to continue it)");
  auto impl = std::make_unique<Impl>();
  impl->dir = dir;
  impl->file = dir / kStepsFileName;
  impl->info = info;
  impl->info.rollout_names.clear();  // names arrive with their rollouts (begin_rollout)
  impl->options = options;
  impl->fields = fields_for(info.feature_dim);
  impl->row_bytes = row_size(info.feature_dim);
  impl->fd = ::open(impl->file.c_str(), O_RDWR | O_CREAT | O_EXCL | O_CLOEXEC, 0644);
  if (impl->fd < 0)
    throw DatasetError(Reason::kIo, impl->file, "cannot create (" + errno_text() + ")");
  const std::vector<std::uint8_t> header = make_header(impl->fields, 0);
  write_all(impl->fd, header.data(), header.size(), 0, impl->file);
  if (options.sync)
    sync_fd(impl->fd, impl->file);
  write_atomic(dir, kMetaFileName, meta_text(impl->info, 0, 0), options.sync);
  return DatasetWriter(std::move(impl));
}

DatasetWriter DatasetWriter::append(const fs::path& dir, WriterSettings options) {
  recover_dataset(dir);
  const Dataset ds = load_dataset(dir);
  auto impl = std::make_unique<Impl>();
  impl->dir = dir;
  impl->file = dir / kStepsFileName;
  impl->info = ds.info;
  impl->options = options;
  impl->fields = fields_for(ds.info.feature_dim);
  impl->row_bytes = row_size(ds.info.feature_dim);
  impl->rows = ds.size();
  impl->rollouts = distinct_rollouts(ds);
  impl->ids.insert(ds.rollout.begin(), ds.rollout.end());
  // A header written by another tool may have another size: only ours can be grown in place.
  std::uint64_t size = 0;
  const NpyHeader h = read_steps_header(impl->file, ds.info, &size);
  if (h.total != impl->header_bytes())
    throw DatasetError(Reason::kBadHeader, impl->file,
                       "NPY header is " + std::to_string(h.total) +
                           " bytes, not this writer's fixed size " +
                           std::to_string(impl->header_bytes()) + ": cannot append in place");
  impl->fd = ::open(impl->file.c_str(), O_RDWR | O_CLOEXEC);
  if (impl->fd < 0)
    throw DatasetError(Reason::kIo, impl->file, "cannot open (" + errno_text() + ")");
  return DatasetWriter(std::move(impl));
}

const DatasetInfo& DatasetWriter::info() const {
  return impl_->info;
}

void DatasetWriter::begin_rollout(std::int32_t id, const std::string& name) {
  Impl& w = *impl_;
  if (w.open)
    throw std::logic_error("DatasetWriter::begin_rollout: rollout " + std::to_string(w.id) +
                           " is still open");
  if (w.ids.count(id))
    throw std::invalid_argument("DatasetWriter::begin_rollout: rollout " + std::to_string(id) +
                                " was already written");
  w.open = true;
  w.id = id;
  w.name = name;
  w.pending.clear();
}

void DatasetWriter::add_step(double time, std::int32_t step_index, std::int32_t terrain_label,
                             const state::State& s, const state::Action& a,
                             const float* row_features) {
  Impl& w = *impl_;
  if (!w.open)
    throw std::logic_error("DatasetWriter::add_step: no open rollout");
  if (!w.pending.empty() && step_index <= w.last_step)
    throw std::invalid_argument("DatasetWriter::add_step: step " + std::to_string(step_index) +
                                " does not follow step " + std::to_string(w.last_step));
  if (terrain_label < kUnknownTerrain ||
      terrain_label >= static_cast<std::int32_t>(w.info.terrain_names.size()))
    throw std::invalid_argument("DatasetWriter::add_step: terrain label " +
                                std::to_string(terrain_label) + " out of range");
  if (w.info.feature_dim > 0 && !row_features)
    throw std::invalid_argument("DatasetWriter::add_step: features missing");
  const std::size_t at = w.pending.size();
  w.pending.resize(at + w.row_bytes);
  encode_row(w.pending.data() + at, time, w.id, step_index, terrain_label, s, a, row_features,
             w.info.feature_dim);
  w.last_step = step_index;
}

void DatasetWriter::end_rollout() {
  Impl& w = *impl_;
  if (!w.open)
    throw std::logic_error("DatasetWriter::end_rollout: no open rollout");
  w.open = false;
  if (w.pending.empty())
    return;
  const std::uint64_t n = w.pending.size() / w.row_bytes;
  const bool named = !w.name.empty() && w.info.rollout_names.count(w.id) == 0;
  try {
    // 1. rows after the committed ones
    write_all(w.fd, w.pending.data(), w.pending.size(), w.header_bytes() + w.rows * w.row_bytes,
              w.file);
    if (w.options.sync)
      sync_fd(w.fd, w.file);
    // 2. the commit point: the header's row count
    const std::vector<std::uint8_t> header = make_header(w.fields, w.rows + n);
    write_all(w.fd, header.data(), header.size(), 0, w.file);
    if (w.options.sync)
      sync_fd(w.fd, w.file);
    // 3. meta.json (atomic replacement)
    if (named)
      w.info.rollout_names[w.id] = w.name;
    write_atomic(w.dir, kMetaFileName, meta_text(w.info, w.rows + n, w.rollouts + 1),
                 w.options.sync);
  } catch (const std::exception& e) {
    // Back to the last committed rollout (a full disk, an I/O error): the old header (same size,
    // needs no new space), the file cut to the committed rows, meta.json as it was; the files
    // load as before this rollout.
    if (named)
      w.info.rollout_names.erase(w.id);
    w.pending.clear();
    bool restored = true;
    try {
      const std::vector<std::uint8_t> header = make_header(w.fields, w.rows);
      write_all(w.fd, header.data(), header.size(), 0, w.file);
      restored =
          ::ftruncate(w.fd, static_cast<off_t>(w.header_bytes() + w.rows * w.row_bytes)) == 0;
      sync_fd(w.fd, w.file);
    } catch (const std::exception&) {
      restored = false;
    }
    throw DatasetError(
        Reason::kIo, w.dir,
        std::string(e.what()) + "; rollout " + std::to_string(w.id) + " was not recorded, " +
            (restored ? "the data set keeps its " + std::to_string(w.rollouts) +
                            " committed rollouts (" + std::to_string(w.rows) + " rows)"
                      : "and the files could not be restored: run `roachlab "
                        "dataset recover` on the folder"));
  }
  w.rows += n;
  ++w.rollouts;
  w.ids.insert(w.id);
  w.pending.clear();
}

void DatasetWriter::abort_rollout() {
  impl_->open = false;
  impl_->pending.clear();
}

void DatasetWriter::write_rollout(const Dataset& ds, std::size_t begin, std::size_t end) {
  if (begin >= end || end > ds.size())
    throw std::invalid_argument("DatasetWriter::write_rollout: bad row range");
  if (ds.info.feature_dim != impl_->info.feature_dim)
    throw std::invalid_argument("DatasetWriter::write_rollout: feature_dim differs");
  const std::int32_t id = ds.rollout[begin];
  for (std::size_t i = begin; i < end; ++i)
    if (ds.rollout[i] != id)
      throw std::invalid_argument("DatasetWriter::write_rollout: rows of several rollouts");
  const auto name = ds.info.rollout_names.find(id);
  begin_rollout(id, name == ds.info.rollout_names.end() ? std::string() : name->second);
  for (std::size_t i = begin; i < end; ++i)
    add_step(ds.t[i], ds.step[i], ds.terrain[i], ds.states[i], ds.actions[i], ds.features_of(i));
  end_rollout();
}

std::uint64_t DatasetWriter::committed_rows() const {
  return impl_->rows;
}
std::uint64_t DatasetWriter::committed_rollouts() const {
  return impl_->rollouts;
}

}  // namespace roachlab::data
