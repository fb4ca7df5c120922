// Ensembles: members must match, the mean prediction, the file format (round trip, a model file
// as an ensemble of one, every corruption a ModelFormatError), the rollout bootstrap and
// train_ensemble's shared validation split.
#include "roachlab/learning/ensemble.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <filesystem>
#include <map>
#include <set>

#include "roachlab/learning/model_io.hpp"
#include "synthetic_dynamics.hpp"
#include "test_helpers.hpp"

namespace roachlab::learning {
namespace {

using Reason = ModelFormatError::Reason;

std::unique_ptr<DynamicsModel> plain(std::uint64_t seed, std::vector<int> hidden = {16, 16},
                                     Frame frame = Frame::kWorld) {
  PlainModelSettings s;
  s.hidden = std::move(hidden);
  s.seed = seed;
  s.layout.frame = frame;
  auto m = std::make_unique<PlainModel>(s);
  test::random_normalizers(*m, seed + 100);
  return m;
}

Ensemble ensemble_of(int k) {
  std::vector<std::unique_ptr<DynamicsModel>> members;
  for (int i = 0; i < k; ++i)
    members.push_back(plain(10 + static_cast<std::uint64_t>(i)));
  return Ensemble(std::move(members));
}

Reason reason_of(const std::vector<std::uint8_t>& bytes) {
  try {
    ensemble_from_bytes(bytes.data(), bytes.size());
  } catch (const ModelFormatError& e) {
    return e.reason();
  }
  ADD_FAILURE() << "no error for " << bytes.size() << " bytes";
  return Reason::kIo;
}

TEST(LearningEnsemble, MembersMustMatchInKindShapeAndFrame) {
  std::vector<std::unique_ptr<DynamicsModel>> none;
  EXPECT_THROW(Ensemble(std::move(none)), std::invalid_argument);
  std::vector<std::unique_ptr<DynamicsModel>> with_null;
  with_null.push_back(plain(1));
  with_null.push_back(nullptr);
  EXPECT_THROW(Ensemble(std::move(with_null)), std::invalid_argument);
  std::vector<std::unique_ptr<DynamicsModel>> widths;
  widths.push_back(plain(1, {16, 16}));
  widths.push_back(plain(2, {16, 8}));
  EXPECT_THROW(Ensemble(std::move(widths)), std::invalid_argument);
  std::vector<std::unique_ptr<DynamicsModel>> frames;
  frames.push_back(plain(1));
  frames.push_back(plain(2, {16, 16}, Frame::kHeading));
  EXPECT_THROW(Ensemble(std::move(frames)), std::invalid_argument);
  std::vector<std::unique_ptr<DynamicsModel>> kinds;
  kinds.push_back(plain(1));
  kinds.push_back(std::make_unique<ImageConditionedModel>());
  EXPECT_THROW(Ensemble(std::move(kinds)), std::invalid_argument);
  std::vector<std::unique_ptr<DynamicsModel>> many;
  for (int i = 0; i <= kMaxMembers; ++i)
    many.push_back(plain(1, {2}));
  EXPECT_THROW(Ensemble(std::move(many)), std::invalid_argument);
}

TEST(LearningEnsemble, PredictsTheMembersMeanAndCopiesDeeply) {
  const Ensemble e = ensemble_of(3);
  const Matrix s = test::random_matrix(24, 7, 1);
  const Matrix a = test::random_matrix(2, 7, 2);
  const Matrix mean =
      (e.member(0).predict(s, a) + e.member(1).predict(s, a) + e.member(2).predict(s, a)) / 3.0f;
  EXPECT_LT(test::max_rel_diff(e.predict(s, a), mean), 1e-5);
  // The members differ, so the mean is not any one of them.
  EXPECT_GT((e.member(0).predict(s, a) - e.member(1).predict(s, a)).norm(), 1e-3);
  Ensemble copy = e;
  copy.member(0).layers()[0].weight.setZero();
  EXPECT_LT(test::max_rel_diff(e.predict(s, a), mean), 1e-5) << "the copy shares layers";
}

TEST(LearningEnsemble, FileRoundTripAndAModelFileIsAnEnsembleOfOne) {
  const Ensemble e = ensemble_of(3);
  const Matrix s = test::random_matrix(24, 5, 3);
  const Matrix a = test::random_matrix(2, 5, 4);
  const auto bytes = ensemble_to_bytes(e);
  EXPECT_TRUE(is_ensemble_bytes(bytes.data(), bytes.size()));
  const Ensemble back = ensemble_from_bytes(bytes.data(), bytes.size());
  ASSERT_EQ(back.size(), 3);
  for (int m = 0; m < 3; ++m)
    EXPECT_EQ(back.member(m).predict(s, a), e.member(m).predict(s, a)) << "member " << m;

  const auto dir = std::filesystem::temp_directory_path() / "roachlab_ensemble_test";
  std::filesystem::create_directories(dir);
  save_ensemble(e, dir / "e.rlm");
  EXPECT_EQ(load_ensemble(dir / "e.rlm").size(), 3);
  EXPECT_FALSE(std::filesystem::exists(dir / "e.rlm.tmp"));
  // A model file loads as an ensemble of one, and an ensemble of one saves as a model file.
  e.member(1).save(dir / "one.rlm");
  const Ensemble one = load_ensemble(dir / "one.rlm");
  ASSERT_EQ(one.size(), 1);
  EXPECT_EQ(one.predict(s, a), e.member(1).predict(s, a));
  save_ensemble(one, dir / "one_again.rlm");
  EXPECT_EQ(load_model(dir / "one_again.rlm")->predict(s, a), e.member(1).predict(s, a));
  // load_model refuses an ensemble file with a clear reason.
  try {
    load_model(dir / "e.rlm");
    ADD_FAILURE() << "load_model read an ensemble";
  } catch (const ModelFormatError& err) {
    EXPECT_EQ(err.reason(), Reason::kBadMagic);
  }
  std::filesystem::remove_all(dir);
}

TEST(LearningEnsemble, EveryCorruptionIsAModelFormatError) {
  const auto bytes = ensemble_to_bytes(ensemble_of(2));
  // Every cut: truncated (or, cut inside the magic, not an ensemble and not a model).
  for (std::size_t n = 0; n < bytes.size(); n += 1 + n / 7) {
    const std::vector<std::uint8_t> cut(bytes.begin(), bytes.begin() + static_cast<long>(n));
    const Reason r = reason_of(cut);
    if (n >= 8) {
      EXPECT_EQ(r, Reason::kTruncated) << "cut at " << n;
    }
  }
  // A flipped byte in a member: the outer checksum catches it.
  auto flipped = bytes;
  flipped[bytes.size() / 2] ^= 0x40;
  EXPECT_EQ(reason_of(flipped), Reason::kChecksumMismatch);
  auto version = bytes;
  version[8] = 9;
  EXPECT_EQ(reason_of(version), Reason::kUnsupportedVersion);
  auto count = bytes;
  count[12] = 0;
  EXPECT_EQ(reason_of(count), Reason::kMalformed);
  auto trailing = bytes;
  trailing.insert(trailing.end() - 4, 0);
  EXPECT_EQ(reason_of(trailing), Reason::kMalformed);
  auto huge = bytes;
  huge[16 + 7] = 0x7f;  // member 0's size: far beyond the file
  EXPECT_EQ(reason_of(huge), Reason::kTruncated);
}

TEST(LearningEnsemble, BootstrapDrawsWholeRolloutsWithFreshIdsAndKeepsTheHeldOut) {
  test::SyntheticSettings o;
  o.rollouts = 12;
  o.steps = 6;
  const TrainingData d = test::make_synthetic_data(o);
  const std::vector<std::int64_t> held{3, 7};
  const TrainingData b = bootstrap_rollouts(d, held, 5);
  // Ten training rollouts drawn ten times, plus the two held out.
  EXPECT_EQ(b.size(), 12 * 6);
  std::map<std::int64_t, std::vector<Eigen::Index>> by_id;
  for (Eigen::Index i = 0; i < b.size(); ++i)
    by_id[b.rollout_ids[static_cast<std::size_t>(i)]].push_back(i);
  EXPECT_EQ(by_id.size(), 12u);
  std::set<std::int64_t> originals_drawn;
  const std::int64_t max_id = *std::max_element(d.rollout_ids.begin(), d.rollout_ids.end());
  for (const auto& [id, cols] : by_id) {
    ASSERT_EQ(cols.size(), 6u);
    if (id == 3 || id == 7) {
      for (std::size_t j = 0; j < 6; ++j)
        EXPECT_EQ(b.states.col(cols[j]), d.states.col(id * 6 + static_cast<long>(j)));
      continue;
    }
    EXPECT_GT(id, max_id) << "a drawn copy must get a fresh id";
    // The copy is one original training rollout, in order, steps included.
    std::int64_t source = -1;
    for (std::int64_t r = 0; r < 12; ++r)
      if (b.states.col(cols[0]) == d.states.col(r * 6))
        source = r;
    ASSERT_GE(source, 0);
    EXPECT_NE(source, 3);
    EXPECT_NE(source, 7);
    originals_drawn.insert(source);
    for (std::size_t j = 0; j < 6; ++j) {
      EXPECT_EQ(b.deltas.col(cols[j]), d.deltas.col(source * 6 + static_cast<long>(j)));
      EXPECT_EQ(b.steps[static_cast<std::size_t>(cols[j])], static_cast<std::int32_t>(j));
    }
  }
  EXPECT_LT(originals_drawn.size(), 10u) << "ten draws with replacement repeated none";
  // Seeded: the same seed draws the same, another seed differs.
  EXPECT_EQ(bootstrap_rollouts(d, held, 5).states, b.states);
  EXPECT_NE(bootstrap_rollouts(d, held, 6).states, b.states);
  EXPECT_EQ(bootstrap_rollouts(d, held, 5, 3).size(), 3 * 6 + 2 * 6);
  std::vector<std::int64_t> all;
  for (std::int64_t r = 0; r < 12; ++r)
    all.push_back(r);
  EXPECT_THROW(bootstrap_rollouts(d, all, 1), std::invalid_argument);
}

TEST(LearningEnsemble, ExplicitValidationRolloutsAreTheSplit) {
  const std::vector<std::int64_t> ids{4, 4, 5, 5, 6, 9, 9};
  const RolloutSplit s = split_by_ids(ids, {9, 5});
  EXPECT_EQ(s.validation_rollouts, (std::vector<std::int64_t>{5, 9}));
  EXPECT_EQ(s.validation, (std::vector<Eigen::Index>{2, 3, 5, 6}));
  EXPECT_EQ(s.train, (std::vector<Eigen::Index>{0, 1, 4}));
  EXPECT_THROW(split_by_ids(ids, {8}), std::invalid_argument);
  EXPECT_THROW(split_by_ids(ids, {4, 5, 6, 9}), std::invalid_argument);
  TrainSettings t;
  t.validation_rollouts = {6};
  EXPECT_EQ(training_split(ids, t).validation_rollouts, (std::vector<std::int64_t>{6}));
  t.validation_rollouts.clear();
  t.validation_fraction = 0.0;
  EXPECT_TRUE(training_split(ids, t).validation.empty());
}

TEST(LearningEnsemble, MembersShareTheSplitDifferAndTheMeanBeatsTheirAverage) {
  test::SyntheticSettings o;
  o.rollouts = 40;
  o.steps = 25;
  o.noise = 0.002;
  const TrainingData d = test::make_synthetic_data(o);
  std::vector<std::unique_ptr<DynamicsModel>> members;
  for (int m = 0; m < 3; ++m)
    members.push_back(plain(20 + static_cast<std::uint64_t>(m), {32, 32}));
  Ensemble e(std::move(members));
  TrainSettings t;
  t.epochs = 8;
  t.batch_size = 100;
  t.threads = 1;
  t.seed = 3;
  t.validation_fraction = 0.2;
  std::vector<int> seen_members;
  t.on_epoch = [&](const EpochReport& r) { seen_members.push_back(r.member); };
  const EnsembleTrainResult r = train_ensemble(e, d, t, /*bootstrap=*/true);
  ASSERT_EQ(r.members.size(), 3u);
  EXPECT_EQ(r.validation_rollouts.size(), 8u);
  for (const auto& m : r.members)
    EXPECT_EQ(m.validation_rollouts, r.validation_rollouts);
  EXPECT_EQ(seen_members, (std::vector<int>{0, 0, 0, 0, 0, 0, 0, 0, 1, 1, 1, 1,
                                            1, 1, 1, 1, 2, 2, 2, 2, 2, 2, 2, 2}));
  // On the shared held-out rollouts: squared error is convex, so the mean prediction's error is
  // at most the members' average error (Jensen), and strictly below when the members differ.
  const RolloutSplit split = split_by_ids(d.rollout_ids, r.validation_rollouts);
  Matrix s(24, static_cast<Eigen::Index>(split.validation.size()));
  Matrix a(2, s.cols()), y(24, s.cols());
  for (Eigen::Index j = 0; j < s.cols(); ++j) {
    const Eigen::Index i = split.validation[static_cast<std::size_t>(j)];
    s.col(j) = d.states.col(i);
    a.col(j) = d.actions.col(i);
    y.col(j) = d.deltas.col(i);
  }
  auto sq = [&](const Matrix& p) { return static_cast<double>((p - y).squaredNorm()); };
  double members_avg = 0.0;
  for (int m = 0; m < 3; ++m)
    members_avg += sq(e.member(m).predict(s, a)) / 3.0;
  const double mean_err = sq(e.predict(s, a));
  EXPECT_LT(mean_err, members_avg * 0.999);
  EXPECT_GT((e.member(0).predict(s, a) - e.member(1).predict(s, a)).norm(), 1e-4);
  // Without bootstrap the members still differ (own initialisation and order) and share the split.
  Ensemble e2 = e;
  const EnsembleTrainResult r2 = train_ensemble(e2, d, t, /*bootstrap=*/false);
  EXPECT_EQ(r2.validation_rollouts, r.validation_rollouts);
  EXPECT_EQ(r2.members[0].train_samples,
            d.size() - static_cast<Eigen::Index>(split.validation.size()));
}

}  // namespace
}  // namespace roachlab::learning
