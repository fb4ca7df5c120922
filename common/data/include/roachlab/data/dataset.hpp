// The on-disk data set of robot rollouts (format "roachlab-dataset", version 1).
//
// A data set is a DIRECTORY with two files:
//
//   meta.json   UTF-8 JSON object:
//                 "format": "roachlab-dataset", "version": 1,
//                 "steps_file": "steps.npy", "control_period_s": 0.1,
//                 "state_names": the 24 names of roachlab::state::state_name (s_ prefix dropped),
//                 "action_names": ["left", "right"], "action_unit": "rev/s",
//                 "fields": [["t", "<f8"], ["rollout", "<i4"], ...]   (the NPY layout, below),
//                 "feature_dim": F, "feature_extractor": "texture/1+proj5" ("" when F = 0),
//                 "terrain_names": ["carpet", "styrofoam", "gravel", "turf"]  (label -> name),
//                 "rows": N, "rollouts": R, "rollout_names": {"<id>": "<name>", ...},
//                 "source": free text
//   steps.npy   NPY 1.0 file holding a 1-D STRUCTURED array of N rows, little-endian, packed:
//                 t        <f8  time since the rollout's first step [s]
//                 rollout  <i4  rollout id (unique in the data set)
//                 step     <i4  step index inside the rollout (0-based, 10 Hz)
//                 terrain  <i4  terrain label (index into terrain_names; -1 = unknown)
//                 s_x ... s_vbat   24 x <f8   the state (roachlab/state/state.hpp, SI units)
//                 a_left, a_right  2 x <f8    the action applied during (t, t+1] [rev/s]
//                 f_0 ... f_{F-1}  F x <f4    terrain features of the rollout (may be absent)
//               so `pandas.DataFrame(np.load("steps.npy"))` gives one column per value.
//
// Rows of one rollout are contiguous and in step order. Row i and row i+1 form a TRANSITION
// (s(t) -> s(t+1) under a(t)) exactly when they have the same rollout and step[i+1] = step[i]+1;
// rows that were dropped (bad measurements) therefore break transitions, never fake them.
//
// Crash safety (DatasetWriter): the NPY header has a fixed, padded size (a multiple of 64 bytes
// with room for a 20-digit row count), so the row count can be rewritten in place. A rollout is
// committed by (1) appending its rows and fsync, (2) rewriting the header's shape and fsync,
// (3) replacing meta.json atomically (write meta.json.tmp, fsync, rename). The NPY header is the
// commit point: a crash loses at most the rollout being written. Its rows may remain as trailing
// bytes after the committed ones (numpy ignores them); load_dataset() reports them as an error
// and recover_dataset() (or DatasetWriter::append) truncates them and rewrites meta.json.
#pragma once

#include <cstdint>
#include <filesystem>
#include <map>
#include <memory>
#include <optional>
#include <stdexcept>
#include <string>
#include <vector>

#include "roachlab/state/state.hpp"

namespace roachlab::data {

inline constexpr const char* kDatasetFormatName = "roachlab-dataset";
inline constexpr int kDatasetFormatVersion = 1;
inline constexpr const char* kMetaFileName = "meta.json";
inline constexpr const char* kStepsFileName = "steps.npy";
inline constexpr int kMaxFeatureDim = 256;  // keeps the NPY header below numpy's 10,000 chars
inline constexpr std::int32_t kUnknownTerrain = -1;

// The simulator's terrain order (roachlab::sim::Terrain): carpet, styrofoam, gravel, turf.
std::vector<std::string> default_terrain_names();

class DatasetError : public std::runtime_error {
 public:
  enum class Reason {
    kIo,                  // cannot open / read / write / create
    kBadMeta,             // meta.json is not valid JSON or misses / mistypes a key
    kUnsupportedVersion,  // format name or version this build does not read
    kLayoutMismatch,      // state names or NPY fields differ from what this build expects
    kBadHeader,           // steps.npy is not an NPY file or its header is malformed
    kTruncated,           // steps.npy is shorter than its header announces
    kTrailingBytes,       // steps.npy has bytes after the announced rows (interrupted write)
    kCountMismatch,       // meta.json counts disagree with steps.npy
    kBadValue,            // a value out of range (terrain label, ordering of rows)
  };
  // what() = "<file>: <problem>".
  DatasetError(Reason reason, const std::filesystem::path& file, const std::string& problem);
  Reason reason() const { return reason_; }
  const std::filesystem::path& file() const { return file_; }
  const std::string& problem() const { return problem_; }

 private:
  Reason reason_;
  std::filesystem::path file_;
  std::string problem_;
};

struct DatasetInfo {
  int feature_dim = 0;            // F, 0..kMaxFeatureDim
  std::string feature_extractor;  // id of what produced the features ("" when F = 0)
  std::vector<std::string> terrain_names = default_terrain_names();
  std::string source;                                 // free text (where the data came from)
  double control_period = 0.1;                        // [s]
  std::map<std::int32_t, std::string> rollout_names;  // optional, e.g. the lab's folder/index
};

// In-memory data set, one entry per row in each column.
struct Dataset {
  DatasetInfo info;
  std::vector<double> t;
  std::vector<std::int32_t> rollout;
  std::vector<std::int32_t> step;
  std::vector<std::int32_t> terrain;
  std::vector<state::State> states;
  std::vector<state::Action> actions;
  std::vector<float> features;  // size() * info.feature_dim, row-major

  std::size_t size() const { return t.size(); }
  bool empty() const { return t.empty(); }
  void reserve(std::size_t rows);
  // Appends a row. `row_features` must point at info.feature_dim values (ignored when F = 0).
  // Throws std::invalid_argument for a terrain label outside [-1, terrain_names.size()).
  void add_row(double time, std::int32_t rollout_id, std::int32_t step_index,
               std::int32_t terrain_label, const state::State& s, const state::Action& a,
               const float* row_features = nullptr);
  const float* features_of(std::size_t row) const {
    return features.data() + row * static_cast<std::size_t>(info.feature_dim);
  }
};

// Contiguous row range of one rollout.
struct RolloutRange {
  std::int32_t id = 0;
  std::size_t begin = 0, end = 0;  // [begin, end)
};
std::vector<RolloutRange> rollout_ranges(const Dataset& ds);
// Rows i such that (i, i+1) is a transition (same rollout, next step).
std::vector<std::size_t> transition_rows(const Dataset& ds);
// Distinct rollout ids, ascending.
std::vector<std::int32_t> rollout_ids(const Dataset& ds);
// Rows of the given rollouts (a copy; same info, rollout_names restricted to them).
Dataset select_rollouts(const Dataset& ds, const std::vector<std::int32_t>& ids);
// The rollouts recorded on terrain `name` (one of info.terrain_names; a rollout's terrain is its
// first row's). Throws std::invalid_argument for a name the data set does not know (naming the
// ones it does) or when no rollout is on it.
Dataset select_terrain(const Dataset& ds, const std::string& name);
// Throws std::invalid_argument unless every row carries a terrain label in [0, terrain_names):
// what a one-hot model needs (an unlabelled row would train on an all-zero label).
void check_terrain_labels(const Dataset& ds);

// The rows of several data sets, in order. They must agree on feature_dim, feature_extractor,
// terrain_names and control_period, and no rollout id may appear in two of them
// (std::invalid_argument otherwise). Sources are joined with "; ".
Dataset concat_datasets(const std::vector<const Dataset*>& parts);
// The same, for data sets recorded independently (whose rollout ids may repeat, such as two
// `roachlab collect` runs): part k's rollouts get new ids after every id of parts 0..k-1, in the
// same order, names kept. The other checks of concat_datasets apply.
Dataset join_datasets(const std::vector<const Dataset*>& parts);

// NPY field names in file order ("t", "rollout", "step", "terrain", "s_x", ..., "f_<F-1>").
std::vector<std::string> field_names(int feature_dim);

// Writes a whole data set (replacing any data set in `dir`; the directory is created). The rows
// must be grouped by rollout and in step order within it (DatasetError kBadValue otherwise).
void write_dataset(const std::filesystem::path& dir, const Dataset& ds);

// Reads and checks meta.json and steps.npy (format name, version, state names, field layout,
// header, exact file size, counts, labels). Throws DatasetError naming the file and the problem.
Dataset load_dataset(const std::filesystem::path& dir);

struct RecoveryReport {
  std::uint64_t rows = 0;           // committed rows kept
  std::uint64_t dropped_bytes = 0;  // trailing bytes removed from steps.npy
  bool meta_rewritten = false;      // meta.json counts were brought in line with steps.npy
};
// Repairs the aftermath of an interrupted DatasetWriter: truncates steps.npy to the rows its
// header announces and rewrites meta.json's counts. Throws DatasetError for damage it cannot
// repair (bad header, truncated committed rows, layout mismatch).
RecoveryReport recover_dataset(const std::filesystem::path& dir);

struct WriterSettings {
  bool sync = true;  // fsync at every commit (off only for tests / bulk conversions)
};

// Live recorder: rollouts are buffered in memory and committed one at a time (see the top).
class DatasetWriter {
 public:
  // Starts a new data set in `dir` (created if needed). Refuses (DatasetError kIo) if `dir`
  // already holds meta.json or steps.npy. info.rollout_names is ignored: names come with
  // begin_rollout().
  static DatasetWriter create(const std::filesystem::path& dir, const DatasetInfo& info,
                              WriterSettings options = {});
  // Continues an existing data set: recover_dataset() first, then appends after its rows.
  static DatasetWriter append(const std::filesystem::path& dir, WriterSettings options = {});

  DatasetWriter(DatasetWriter&&) noexcept;
  DatasetWriter& operator=(DatasetWriter&&) noexcept;
  DatasetWriter(const DatasetWriter&) = delete;
  DatasetWriter& operator=(const DatasetWriter&) = delete;
  // Discards an unfinished rollout (nothing of it reaches the files).
  ~DatasetWriter();

  const DatasetInfo& info() const;
  // Starts a rollout. Throws std::logic_error if one is open, std::invalid_argument if the id
  // was already written.
  void begin_rollout(std::int32_t id, const std::string& name = "");
  // Adds a row to the open rollout (steps must increase). Features: info().feature_dim values.
  void add_step(double time, std::int32_t step_index, std::int32_t terrain_label,
                const state::State& s, const state::Action& a, const float* row_features = nullptr);
  // Commits the open rollout (rows, header, meta.json). An empty rollout is simply closed.
  void end_rollout();
  void abort_rollout();
  // Writes rows [begin, end) of `ds` as one rollout (begin_rollout + add_step + end_rollout).
  void write_rollout(const Dataset& ds, std::size_t begin, std::size_t end);

  std::uint64_t committed_rows() const;
  std::uint64_t committed_rollouts() const;

 private:
  struct Impl;
  explicit DatasetWriter(std::unique_ptr<Impl> impl);
  std::unique_ptr<Impl> impl_;
};

}  // namespace roachlab::data
