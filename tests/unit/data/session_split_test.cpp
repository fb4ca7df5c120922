// Split by recording session in time: later sessions held out per terrain, on a hand-made data
// set and on the real lab logs (no session on both sides, every test session later than every
// training session of its terrain).
#include "roachlab/data/session_split.hpp"

#include <gtest/gtest.h>

#include <set>
#include <string>

#include "roachlab/data/lab_import.hpp"
#include "shared_data.hpp"

using namespace roachlab;

namespace {

// Rollouts of the given (terrain, session) pairs, two rows each, named "<session>/<i>".
data::Dataset with_sessions(const std::vector<std::pair<int, std::string>>& rollouts) {
  data::Dataset ds;
  for (std::size_t r = 0; r < rollouts.size(); ++r) {
    const auto id = static_cast<std::int32_t>(r);
    for (int k = 0; k < 2; ++k)
      ds.add_row(0.1 * k, id, k, rollouts[r].first, state::State{}, {1.0, 1.0});
    ds.info.rollout_names[id] = rollouts[r].second + "/" + std::to_string(r);
  }
  return ds;
}

}  // namespace

TEST(DataSessionSplit, HoldsOutTheLatestSessionsOfEachTerrain) {
  // terrain 0: sessions a (3 rollouts), b (3), c (4); terrain 1: x (2), y (2); listed out of order
  const data::Dataset ds = with_sessions({{0, "t0_2018_01_02"},
                                          {0, "t0_2018_02_01"},
                                          {1, "t1_2018_03_01"},
                                          {0, "t0_2018_01_01"},
                                          {0, "t0_2018_02_01"},
                                          {0, "t0_2018_01_02"},
                                          {1, "t1_2018_03_02"},
                                          {0, "t0_2018_01_01"},
                                          {0, "t0_2018_02_01"},
                                          {0, "t0_2018_01_01"},
                                          {0, "t0_2018_02_01"},
                                          {0, "t0_2018_01_02"},
                                          {1, "t1_2018_03_01"},
                                          {1, "t1_2018_03_02"}});
  EXPECT_EQ(data::session_of(ds, 0), "t0_2018_01_02");
  const data::SessionSplit s = data::split_by_session_time(ds, 0.3);
  EXPECT_EQ(s.test_sessions, (std::vector<std::string>{"t0_2018_02_01", "t1_2018_03_02"}));
  EXPECT_EQ(s.train_sessions,
            (std::vector<std::string>{"t0_2018_01_01", "t0_2018_01_02", "t1_2018_03_01"}));
  EXPECT_EQ(s.test, (std::vector<std::int32_t>{1, 4, 6, 8, 10, 13}));
  EXPECT_EQ(s.train.size() + s.test.size(), 14u);
  // 0.5: terrain 0 needs b too (4 < 5); terrain 1 keeps its earliest session
  const data::SessionSplit h = data::split_by_session_time(ds, 0.5);
  EXPECT_EQ(h.test.size(), 7u + 2u);
  EXPECT_EQ(h.train_sessions, (std::vector<std::string>{"t0_2018_01_01", "t1_2018_03_01"}));
  // at most all but the earliest session is held out
  const data::SessionSplit all = data::split_by_session_time(ds, 0.99);
  EXPECT_EQ(all.train_sessions, (std::vector<std::string>{"t0_2018_01_01", "t1_2018_03_01"}));
}

TEST(DataSessionSplit, RefusesWhatItCannotSplit) {
  const data::Dataset one = with_sessions({{0, "a"}, {0, "a"}, {1, "b"}, {1, "c"}});
  EXPECT_THROW(data::split_by_session_time(one, 0.2), std::invalid_argument);  // terrain 0
  data::Dataset unnamed = with_sessions({{0, "a"}, {0, "b"}});
  unnamed.info.rollout_names.erase(1);
  EXPECT_THROW(data::split_by_session_time(unnamed, 0.2), std::invalid_argument);
  const data::Dataset ok = with_sessions({{0, "a"}, {0, "b"}});
  EXPECT_THROW(data::split_by_session_time(ok, 0.0), std::invalid_argument);
  EXPECT_THROW(data::split_by_session_time(ok, 1.0), std::invalid_argument);
  EXPECT_NO_THROW(data::split_by_session_time(ok, 0.5));
}

TEST(DataSessionSplit, RealLabLogsSplitInTimeWithNoSessionOnBothSides) {
  const auto folder = test::shared_path("data/velociroach-lab/carpet.csv").parent_path();
  const data::Dataset ds = data::import_lab_logs(folder);
  const data::SessionSplit s = data::split_by_session_time(ds, 0.2);
  const std::set<std::string> train(s.train_sessions.begin(), s.train_sessions.end());
  for (const std::string& t : s.test_sessions) {
    EXPECT_EQ(train.count(t), 0u) << t;
    const std::string terrain = t.substr(0, t.find('_'));
    for (const std::string& r : s.train_sessions) {
      if (r.substr(0, r.find('_')) == terrain) {
        EXPECT_LT(r, t) << "training session " << r << " is not earlier than " << t;
      }
    }
  }
  for (std::int32_t id : s.test)
    EXPECT_EQ(train.count(data::session_of(ds, id)), 0u);
  // about a fifth of each terrain's rollouts, every terrain on both sides
  std::map<std::int32_t, std::pair<int, int>> per_label;  // train, test
  for (const data::RolloutRange& r : data::rollout_ranges(ds)) {
    const bool test = std::binary_search(s.test.begin(), s.test.end(), r.id);
    (test ? per_label[ds.terrain[r.begin]].second : per_label[ds.terrain[r.begin]].first)++;
  }
  ASSERT_EQ(per_label.size(), 4u);
  for (const auto& [label, n] : per_label) {
    const double f = static_cast<double>(n.second) / (n.first + n.second);
    EXPECT_GE(f, 0.2) << label;
    EXPECT_LT(f, 0.35) << label;
  }
}
