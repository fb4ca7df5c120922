// The on-disk data set: round trips, external readability with numpy, crash safety of the live
// writer, and a clear error for each kind of damaged file.
#include "roachlab/data/dataset.hpp"

#include <gtest/gtest.h>
#include <sched.h>
#include <sys/mount.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <cmath>
#include <cstring>
#include <fstream>
#include <random>
#include <sstream>

#include "process.hpp"

namespace fs = std::filesystem;
using namespace roachlab;
using data::Dataset;
using data::DatasetError;
using Reason = data::DatasetError::Reason;

namespace {

class TempDir {
 public:
  TempDir() {
    std::random_device rd;
    path_ = fs::temp_directory_path() /
            ("roachlab_data_test_" + std::to_string(::getpid()) + "_" + std::to_string(rd()));
    fs::create_directories(path_);
  }
  ~TempDir() {
    std::error_code ec;
    fs::remove_all(path_, ec);
  }
  const fs::path& path() const { return path_; }

 private:
  fs::path path_;
};

// A data set with `rollouts` rollouts of `steps` steps and distinct values everywhere.
Dataset make_dataset(int rollouts, int steps, int feature_dim) {
  Dataset ds;
  ds.info.feature_dim = feature_dim;
  ds.info.feature_extractor = feature_dim > 0 ? "test/1" : "";
  ds.info.source = "unit test";
  for (int r = 0; r < rollouts; ++r) {
    ds.info.rollout_names[100 + r] = "session/" + std::to_string(r);
    for (int k = 0; k < steps; ++k) {
      state::State s;
      for (int i = 0; i < state::kStateDim; ++i)
        s[static_cast<std::size_t>(i)] = r * 1000.0 + k * 10.0 + i * 0.001 + 1.0 / 3.0;
      const state::Action a{r + 0.25 * k, -r - 0.5 * k};
      std::vector<float> f(static_cast<std::size_t>(feature_dim));
      for (int j = 0; j < feature_dim; ++j)
        f[static_cast<std::size_t>(j)] = static_cast<float>(r + 0.125 * j);
      ds.add_row(0.1 * k, 100 + r, k, (r % 5) - 1, s, a, f.data());
    }
  }
  return ds;
}

void expect_equal(const Dataset& a, const Dataset& b) {
  ASSERT_EQ(a.size(), b.size());
  EXPECT_EQ(a.t, b.t);
  EXPECT_EQ(a.rollout, b.rollout);
  EXPECT_EQ(a.step, b.step);
  EXPECT_EQ(a.terrain, b.terrain);
  EXPECT_EQ(a.states, b.states);
  EXPECT_EQ(a.actions, b.actions);
  EXPECT_EQ(a.features, b.features);
  EXPECT_EQ(a.info.feature_dim, b.info.feature_dim);
  EXPECT_EQ(a.info.feature_extractor, b.info.feature_extractor);
  EXPECT_EQ(a.info.terrain_names, b.info.terrain_names);
  EXPECT_EQ(a.info.rollout_names, b.info.rollout_names);
  EXPECT_EQ(a.info.source, b.info.source);
}

std::string read_text(const fs::path& p) {
  std::ifstream in(p, std::ios::binary);
  std::ostringstream ss;
  ss << in.rdbuf();
  return ss.str();
}
void write_text(const fs::path& p, const std::string& s) {
  std::ofstream out(p, std::ios::binary | std::ios::trunc);
  out << s;
}

// Expects load_dataset(dir) to throw a DatasetError with `reason`, naming `file` and containing
// `needle`.
void expect_load_error(const fs::path& dir, Reason reason, const fs::path& file,
                       const std::string& needle) {
  try {
    data::load_dataset(dir);
    FAIL() << "load_dataset accepted a damaged data set (expected: " << needle << ")";
  } catch (const DatasetError& e) {
    EXPECT_EQ(static_cast<int>(e.reason()), static_cast<int>(reason)) << e.what();
    EXPECT_EQ(e.file(), file) << e.what();
    EXPECT_NE(std::string(e.what()).find(file.string()), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find(needle), std::string::npos) << e.what();
  }
}

}  // namespace

TEST(DataDataset, RoundTripWithAndWithoutFeatures) {
  for (int f : {0, 3}) {
    TempDir dir;
    const Dataset ds = make_dataset(4, 7, f);
    data::write_dataset(dir.path(), ds);
    const Dataset back = data::load_dataset(dir.path());
    expect_equal(ds, back);
  }
}

TEST(DataDataset, HeaderIsPaddedTo64AndFieldNamesAreDocumented) {
  TempDir dir;
  data::write_dataset(dir.path(), make_dataset(1, 2, 2));
  const std::string npy = read_text(dir.path() / "steps.npy");
  ASSERT_GT(npy.size(), 10u);
  EXPECT_EQ(npy.substr(0, 6), "\x93NUMPY");
  const std::size_t hlen = static_cast<unsigned char>(npy[8]) |
                           (static_cast<std::size_t>(static_cast<unsigned char>(npy[9])) << 8);
  EXPECT_EQ((10 + hlen) % 64, 0u);
  EXPECT_EQ(npy[10 + hlen - 1], '\n');
  const std::vector<std::string> names = data::field_names(2);
  ASSERT_EQ(names.size(), 4u + 24u + 2u + 2u);
  EXPECT_EQ(names[0], "t");
  EXPECT_EQ(names[4], "s_x");
  EXPECT_EQ(names[27], "s_vbat");
  EXPECT_EQ(names[28], "a_left");
  EXPECT_EQ(names[31], "f_1");
  // Size: header + rows * (8 + 3*4 + 26*8 + 2*4).
  EXPECT_EQ(npy.size(), 10 + hlen + 2 * (8 + 12 + 26 * 8 + 8));
}

TEST(DataDataset, NumpyReadsTheFiles) {
  TempDir dir;
  const Dataset ds = make_dataset(3, 5, 2);
  data::write_dataset(dir.path(), ds);
  const std::string script =
      "import numpy as np, json, sys\n"
      "d = sys.argv[1]\n"
      "a = np.load(d + '/steps.npy')\n"
      "m = json.load(open(d + '/meta.json'))\n"
      "assert m['format'] == 'roachlab-dataset' and m['version'] == 1\n"
      "assert list(a.dtype.names) == [f[0] for f in m['fields']]\n"
      "assert a.shape == (m['rows'],)\n"
      "assert len(np.unique(a['rollout'])) == m['rollouts']\n"
      "print('%d %d %.17g %.17g %.17g %d %d %s %s' % (a.shape[0], m['rollouts'],"
      " a['s_vbat'][7], a['a_right'][7], a['f_1'][14], a['terrain'][14], a['step'][14],"
      " m['state_names'][10], m['rollout_names']['102']))\n";
  const fs::path py = dir.path() / "check.py";
  write_text(py, script);
  test::ChildProcess child({ROACHLAB_DATA_PYTHON3, py.string(), dir.path().string()},
                           test::ChildProcess::Output::kCaptureBoth);
  const std::string out = child.read_all_stdout();
  ASSERT_EQ(child.wait(std::chrono::seconds(20)), 0) << out;
  // Row 7 = rollout 1, step 2; row 14 = rollout 2, step 4.
  char buf[256];
  std::snprintf(buf, sizeof buf, "15 3 %.17g %.17g %.17g %d 4 cos_yaw session/2\n",
                ds.states[7][state::kVbat], ds.actions[7][1],
                static_cast<double>(ds.features_of(14)[1]), ds.terrain[14]);
  EXPECT_EQ(out, buf);
}

TEST(DataDataset, TransitionsFollowConsecutiveSteps) {
  Dataset ds;
  const state::State s{};
  const state::Action a{};
  ds.add_row(0.0, 1, 0, 0, s, a);
  ds.add_row(0.1, 1, 1, 0, s, a);
  ds.add_row(0.3, 1, 3, 0, s, a);  // step 2 dropped: no transition 1 -> 3
  ds.add_row(0.4, 1, 4, 0, s, a);
  ds.add_row(0.0, 2, 5, 0, s, a);  // next rollout: no transition 4 -> 5 across rollouts
  ds.add_row(0.1, 2, 6, 0, s, a);
  EXPECT_EQ(data::transition_rows(ds), (std::vector<std::size_t>{0, 2, 4}));
  const auto ranges = data::rollout_ranges(ds);
  ASSERT_EQ(ranges.size(), 2u);
  EXPECT_EQ(ranges[1].begin, 4u);
  EXPECT_EQ(ranges[1].end, 6u);
  EXPECT_THROW(ds.add_row(0, 1, 0, 4, s, a), std::invalid_argument);  // label 4 of 4 names
  EXPECT_THROW(ds.add_row(0, 1, 0, -2, s, a), std::invalid_argument);
}

TEST(DataDataset, SelectTerrainAndTerrainLabels) {
  Dataset ds;
  const state::State s{};
  const state::Action a{};
  for (int r = 0; r < 4; ++r)
    for (int k = 0; k < 3; ++k)
      ds.add_row(0.1 * k, r, k, r % 2 == 0 ? 0 : 3, s, a);  // carpet, turf, carpet, turf
  const Dataset turf = data::select_terrain(ds, "turf");
  EXPECT_EQ(data::rollout_ids(turf), (std::vector<std::int32_t>{1, 3}));
  EXPECT_EQ(turf.size(), 6u);
  EXPECT_THROW(data::select_terrain(ds, "gravel"), std::invalid_argument);  // none on it
  try {
    data::select_terrain(ds, "lava");
    ADD_FAILURE() << "lava accepted";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("carpet, styrofoam, gravel, turf"), std::string::npos)
        << e.what();
  }
  EXPECT_NO_THROW(data::check_terrain_labels(ds));
  ds.add_row(0.0, 9, 0, data::kUnknownTerrain, s, a);  // a row recorded without --terrain
  try {
    data::check_terrain_labels(ds);
    ADD_FAILURE() << "an unlabelled row passed";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("1 of 13 rows"), std::string::npos) << e.what();
  }
}

TEST(DataDataset, WriteRejectsUngroupedRows) {
  TempDir dir;
  Dataset ds = make_dataset(2, 2, 0);
  ds.rollout[3] = ds.rollout[0];  // rollout 100 appears in two blocks
  EXPECT_THROW(data::write_dataset(dir.path(), ds), DatasetError);
  Dataset ds2 = make_dataset(1, 3, 0);
  ds2.step[2] = 0;  // steps go backwards
  EXPECT_THROW(data::write_dataset(dir.path(), ds2), DatasetError);
}

// A recorder on a full disk (a 64 KiB tmpfs in a private mount namespace, root only): the
// rollout that does not fit fails with a clear error, and the folder still loads with every
// rollout committed before it, meta.json and steps.npy agreeing (issue 18: meta said 50 rows,
// steps.npy held 100, and the data set did not load).
TEST(DataDataset, FullDiskKeepsEveryCommittedRolloutLoadable) {
  if (::geteuid() != 0)
    GTEST_SKIP() << "needs root for a tmpfs in a private mount namespace";
  ASSERT_EQ(::unshare(CLONE_NEWNS), 0) << std::strerror(errno);
  ASSERT_EQ(::mount("none", "/", nullptr, MS_REC | MS_PRIVATE, nullptr), 0);
  TempDir dir;
  ASSERT_EQ(::mount("tmpfs", dir.path().c_str(), "tmpfs", 0, "size=64k"), 0)
      << std::strerror(errno);
  const Dataset ds = make_dataset(200, 20, 1);  // 4000 rows of ~230 bytes: far beyond 64 KiB
  std::uint64_t committed = 0, rows = 0;
  std::string error;
  {
    auto w = data::DatasetWriter::create(dir.path(), ds.info);
    for (const auto& r : data::rollout_ranges(ds)) {
      try {
        w.write_rollout(ds, r.begin, r.end);
      } catch (const DatasetError& e) {
        error = e.what();
        break;
      }
      committed = w.committed_rollouts();
      rows = w.committed_rows();
    }
    EXPECT_EQ(w.committed_rollouts(), committed);
  }
  ASSERT_FALSE(error.empty()) << "the disk never filled";
  EXPECT_GT(committed, 3u);
  EXPECT_NE(error.find("was not recorded"), std::string::npos) << error;
  EXPECT_NE(error.find("keeps its " + std::to_string(committed) + " committed rollouts"),
            std::string::npos)
      << error;
  const Dataset back = data::load_dataset(dir.path());
  EXPECT_EQ(back.size(), rows);
  EXPECT_EQ(data::rollout_ranges(back).size(), committed);
  for (std::size_t i = 0; i < back.size(); ++i)
    ASSERT_EQ(back.states[i], ds.states[i]) << "row " << i;
  EXPECT_FALSE(fs::exists(dir.path() / "meta.json.tmp"));
  // Nothing to repair.
  const auto rep = data::recover_dataset(dir.path());
  EXPECT_EQ(rep.dropped_bytes, 0u);
  EXPECT_FALSE(rep.meta_rewritten);
  ::umount(dir.path().c_str());
}

TEST(DataDataset, LiveWriterCommitsEachRolloutAndAppends) {
  TempDir dir;
  const Dataset ds = make_dataset(5, 4, 1);
  {
    auto w = data::DatasetWriter::create(dir.path(), ds.info, {false});
    EXPECT_THROW(data::DatasetWriter::create(dir.path(), ds.info), DatasetError);
    for (const auto& r : data::rollout_ranges(ds)) {
      if (r.id >= 103)
        break;
      w.write_rollout(ds, r.begin, r.end);
      const Dataset now = data::load_dataset(dir.path());  // valid after every commit
      EXPECT_EQ(now.size(), r.end);
    }
    EXPECT_EQ(w.committed_rollouts(), 3u);
    w.begin_rollout(999);
    EXPECT_THROW(w.begin_rollout(1000), std::logic_error);
    w.add_step(0, 0, 0, ds.states[0], ds.actions[0], ds.features_of(0));
    // destroyed with rollout 999 open: it must not reach the files
  }
  EXPECT_EQ(data::load_dataset(dir.path()).size(), 12u);
  {
    auto w = data::DatasetWriter::append(dir.path(), {false});
    EXPECT_EQ(w.committed_rows(), 12u);
    EXPECT_THROW(w.begin_rollout(100), std::invalid_argument);  // already written
    for (const auto& r : data::rollout_ranges(ds))
      if (r.id >= 103)
        w.write_rollout(ds, r.begin, r.end);
  }
  expect_equal(ds, data::load_dataset(dir.path()));
}

TEST(DataDataset, CrashedRecorderLosesOnlyTheOpenRollout) {
  TempDir dir;
  const Dataset ds = make_dataset(4, 6, 2);
  const auto ranges = data::rollout_ranges(ds);
  // A child process records two rollouts, then dies in the middle of writing the third one's rows
  // (simulated: the rows are on disk but the header was never updated), without any cleanup.
  const pid_t pid = ::fork();
  ASSERT_GE(pid, 0);
  if (pid == 0) {
    auto w = data::DatasetWriter::create(dir.path(), ds.info);
    w.write_rollout(ds, ranges[0].begin, ranges[0].end);
    w.write_rollout(ds, ranges[1].begin, ranges[1].end);
    w.begin_rollout(ranges[2].id);
    for (std::size_t i = ranges[2].begin; i < ranges[2].end; ++i)
      w.add_step(ds.t[i], ds.step[i], ds.terrain[i], ds.states[i], ds.actions[i],
                 ds.features_of(i));
    // Half of a row written past the committed data, as an interrupted append would leave it.
    std::ofstream f(dir.path() / "steps.npy", std::ios::binary | std::ios::app);
    f << std::string(100, '\x55');
    f.close();
    ::_exit(0);
  }
  int status = 0;
  ASSERT_EQ(::waitpid(pid, &status, 0), pid);
  ASSERT_TRUE(WIFEXITED(status) && WEXITSTATUS(status) == 0);
  const fs::path npy = dir.path() / "steps.npy";
  expect_load_error(dir.path(), Reason::kTrailingBytes, npy, "100 bytes after the 12 rows");
  const data::RecoveryReport rep = data::recover_dataset(dir.path());
  EXPECT_EQ(rep.rows, 12u);
  EXPECT_EQ(rep.dropped_bytes, 100u);
  EXPECT_FALSE(rep.meta_rewritten);
  const Dataset back = data::load_dataset(dir.path());
  expect_equal(data::select_rollouts(ds, {ranges[0].id, ranges[1].id}), back);
}

TEST(DataDataset, CrashBetweenHeaderAndMetaIsDetectedAndRecovered) {
  TempDir dir;
  const Dataset ds = make_dataset(3, 4, 0);
  const auto ranges = data::rollout_ranges(ds);
  std::string old_meta;
  {
    auto w = data::DatasetWriter::create(dir.path(), ds.info, {false});
    w.write_rollout(ds, ranges[0].begin, ranges[0].end);
    w.write_rollout(ds, ranges[1].begin, ranges[1].end);
    old_meta = read_text(dir.path() / "meta.json");
    w.write_rollout(ds, ranges[2].begin, ranges[2].end);
  }
  write_text(dir.path() / "meta.json", old_meta);  // meta.json of the previous commit
  expect_load_error(dir.path(), Reason::kCountMismatch, dir.path() / "meta.json",
                    "announces 8 rows but steps.npy holds 12");
  const data::RecoveryReport rep = data::recover_dataset(dir.path());
  EXPECT_TRUE(rep.meta_rewritten);
  EXPECT_EQ(data::load_dataset(dir.path()).size(), 12u);
}

TEST(DataDataset, TruncatedFileNamesTheFileAndTheSizes) {
  TempDir dir;
  data::write_dataset(dir.path(), make_dataset(2, 3, 0));
  const fs::path npy = dir.path() / "steps.npy";
  const std::string bytes = read_text(npy);
  write_text(npy, bytes.substr(0, bytes.size() - 10));
  expect_load_error(dir.path(), Reason::kTruncated, npy, "truncated: the header announces 6 rows");
  EXPECT_THROW(data::recover_dataset(dir.path()), DatasetError);  // committed rows lost
  write_text(npy, bytes.substr(0, 40));                           // inside the header
  expect_load_error(dir.path(), Reason::kTruncated, npy, "ends inside the NPY header");
  write_text(npy, "");
  expect_load_error(dir.path(), Reason::kTruncated, npy, "shorter than an NPY header");
}

TEST(DataDataset, MismatchedFilesGiveClearErrors) {
  TempDir dir;
  data::write_dataset(dir.path(), make_dataset(2, 3, 1));
  const fs::path meta = dir.path() / "meta.json";
  const fs::path npy = dir.path() / "steps.npy";
  const std::string meta_ok = read_text(meta);
  const std::string npy_ok = read_text(npy);
  auto replace = [](std::string s, const std::string& from, const std::string& to) {
    const std::size_t p = s.find(from);
    EXPECT_NE(p, std::string::npos) << from;
    if (p != std::string::npos)
      s.replace(p, from.size(), to);
    return s;
  };

  write_text(meta, replace(meta_ok, "\"version\": 1", "\"version\": 2"));
  expect_load_error(dir.path(), Reason::kUnsupportedVersion, meta,
                    "unsupported format version 2 (this build reads version 1)");
  write_text(meta, replace(meta_ok, "\"roachlab-dataset\"", "\"other-format\""));
  expect_load_error(dir.path(), Reason::kUnsupportedVersion, meta, "other-format");
  write_text(meta, replace(meta_ok, "\"cos_yaw\"", "\"yaw\""));
  expect_load_error(dir.path(), Reason::kLayoutMismatch, meta, "state_names");
  write_text(meta, replace(meta_ok, "\"feature_dim\": 1", "\"feature_dim\": 2"));
  expect_load_error(dir.path(), Reason::kLayoutMismatch, meta, "fields do not match");
  write_text(meta, replace(meta_ok, "\"rows\": 6", "\"rows\": \"six\""));
  expect_load_error(dir.path(), Reason::kBadMeta, meta, "rows must be a number");
  write_text(meta, meta_ok.substr(0, meta_ok.size() / 2));
  expect_load_error(dir.path(), Reason::kBadMeta, meta, "offset");
  write_text(meta, meta_ok);

  // NPY with another field layout (same size, so only the header check can tell).
  write_text(npy, replace(npy_ok, "('s_vx', '<f8')", "('s_vq', '<f8')"));
  expect_load_error(dir.path(), Reason::kLayoutMismatch, npy,
                    "field 7 is ('s_vq', '<f8'), expected ('s_vx', '<f8')");
  write_text(npy, replace(npy_ok, "('f_0', '<f4')", "('f_0', '<f8')"));
  expect_load_error(dir.path(), Reason::kLayoutMismatch, npy, "expected ('f_0', '<f4')");
  write_text(npy, replace(npy_ok, "'fortran_order': False", "'fortran_order': True "));
  expect_load_error(dir.path(), Reason::kBadHeader, npy, "fortran_order");
  write_text(npy, replace(npy_ok, "\x93NUMPY", "\x93NUMPZ"));
  expect_load_error(dir.path(), Reason::kBadHeader, npy, "bad magic");
  write_text(npy, npy_ok + std::string(4, '\0'));
  expect_load_error(dir.path(), Reason::kTrailingBytes, npy, "4 bytes after the 6 rows");

  write_text(npy, npy_ok);
  fs::remove(meta);
  expect_load_error(dir.path(), Reason::kIo, meta, "missing");
}

TEST(DataDataset, BadLabelInFileIsRejected) {
  TempDir dir;
  Dataset ds = make_dataset(1, 2, 0);
  data::write_dataset(dir.path(), ds);
  // Overwrite row 1's terrain field (offset 16 in the row) with 9.
  const fs::path npy = dir.path() / "steps.npy";
  std::string bytes = read_text(npy);
  const std::size_t row = 8 + 12 + 26 * 8;
  const std::size_t header = bytes.size() - 2 * row;
  const std::int32_t nine = 9;
  std::memcpy(&bytes[header + row + 16], &nine, 4);
  write_text(npy, bytes);
  expect_load_error(dir.path(), Reason::kBadValue, npy, "row 1: terrain label 9 outside [-1, 4)");
}

namespace {

// Two independently recorded data sets share rollout ids (100, 101, ...): concat refuses them,
// join renumbers the second after the first, keeps rows, order and names; mismatched features
// are refused by both.
TEST(DataDataset, JoinRenumbersRepeatedRolloutIdsAndConcatRefusesThem) {
  const Dataset a = make_dataset(2, 3, 0);  // ids 100, 101
  const Dataset b = make_dataset(3, 2, 0);  // ids 100, 101, 102
  EXPECT_THROW(roachlab::data::concat_datasets({&a, &b}), std::invalid_argument);
  const Dataset j = roachlab::data::join_datasets({&a, &b});
  ASSERT_EQ(j.size(), a.size() + b.size());
  EXPECT_EQ(roachlab::data::rollout_ids(j), (std::vector<std::int32_t>{100, 101, 102, 103, 104}));
  for (std::size_t i = 0; i < b.size(); ++i) {
    const std::size_t r = a.size() + i;
    EXPECT_EQ(j.rollout[r], b.rollout[i] + 2);
    EXPECT_EQ(j.step[r], b.step[i]);
    EXPECT_EQ(j.states[r], b.states[i]);
    EXPECT_EQ(j.actions[r], b.actions[i]);
  }
  EXPECT_EQ(j.info.rollout_names.at(101), "session/1");  // from a
  EXPECT_EQ(j.info.rollout_names.at(102), "session/0");  // b's 100
  EXPECT_EQ(j.info.rollout_names.at(104), "session/2");  // b's 102
  EXPECT_EQ(roachlab::data::transition_rows(j).size(),
            roachlab::data::transition_rows(a).size() + roachlab::data::transition_rows(b).size());
  const Dataset f = make_dataset(1, 2, 4);
  EXPECT_THROW(roachlab::data::join_datasets({&a, &f}), std::invalid_argument);
}

}  // namespace
