#include "roachlab/learning/ensemble.hpp"

#include <algorithm>
#include <chrono>
#include <cstring>
#include <stdexcept>
#include <string>

#include "detail.hpp"
#include "roachlab/core/splitmix64.hpp"
#include "roachlab/learning/model_io.hpp"

namespace roachlab::learning {

namespace {

using Reason = ModelFormatError::Reason;

constexpr std::uint64_t kBootstrapStream = 0xB0075724A9ULL;

void put_u32(std::vector<std::uint8_t>& out, std::uint32_t v) {
  for (int i = 0; i < 4; ++i)
    out.push_back(static_cast<std::uint8_t>(v >> (8 * i)));
}
void put_u64(std::vector<std::uint8_t>& out, std::uint64_t v) {
  for (int i = 0; i < 8; ++i)
    out.push_back(static_cast<std::uint8_t>(v >> (8 * i)));
}
std::uint64_t get_le(const std::uint8_t* p, int bytes) {
  std::uint64_t v = 0;
  for (int i = 0; i < bytes; ++i)
    v |= static_cast<std::uint64_t>(p[i]) << (8 * i);
  return v;
}

std::string describe(const DynamicsModel& m) {
  std::string s = "kind " + std::to_string(static_cast<int>(m.kind())) + ", state " +
                  std::to_string(m.layout().state_dim) + ", action " +
                  std::to_string(m.layout().action_dim) + ", conditioning " +
                  std::to_string(m.conditioning_dim()) + ", frame " +
                  std::to_string(static_cast<int>(m.layout().frame)) + ", architecture";
  for (auto a : m.architecture())
    s += " " + std::to_string(a);
  return s;
}

void check_members(const std::vector<std::unique_ptr<DynamicsModel>>& members) {
  if (members.empty())
    throw std::invalid_argument("an ensemble needs at least one member");
  if (members.size() > static_cast<std::size_t>(kMaxMembers))
    throw std::invalid_argument("an ensemble has at most " + std::to_string(kMaxMembers) +
                                " members, got " + std::to_string(members.size()));
  for (std::size_t i = 0; i < members.size(); ++i)
    if (members[i] == nullptr)
      throw std::invalid_argument("ensemble member " + std::to_string(i) + " is null");
  const DynamicsModel& a = *members.front();
  for (std::size_t i = 1; i < members.size(); ++i) {
    const DynamicsModel& b = *members[i];
    if (b.kind() != a.kind() || !(b.layout() == a.layout()) ||
        b.conditioning_dim() != a.conditioning_dim() || b.architecture() != a.architecture())
      throw std::invalid_argument("ensemble member " + std::to_string(i) + " (" + describe(b) +
                                  ") differs from member 0 (" + describe(a) + ")");
  }
}

}  // namespace

Ensemble::Ensemble(std::vector<std::unique_ptr<DynamicsModel>> members)
    : members_(std::move(members)) {
  check_members(members_);
}

Ensemble::Ensemble(const Ensemble& other) {
  members_.reserve(other.members_.size());
  for (const auto& m : other.members_)
    members_.push_back(m->clone());
}

Ensemble& Ensemble::operator=(const Ensemble& other) {
  if (this != &other)
    *this = Ensemble(other);
  return *this;
}

Matrix Ensemble::predict(const ConstMatrixRef& state, const ConstMatrixRef& action,
                         const ConstMatrixRef& conditioning) const {
  Matrix sum = members_.front()->predict(state, action, conditioning);
  for (std::size_t i = 1; i < members_.size(); ++i)
    sum += members_[i]->predict(state, action, conditioning);
  sum /= static_cast<float>(members_.size());
  return sum;
}

bool is_ensemble_bytes(const std::uint8_t* data, std::size_t size) {
  return size >= sizeof(kEnsembleMagic) &&
         std::memcmp(data, kEnsembleMagic, sizeof(kEnsembleMagic)) == 0;
}

std::vector<std::uint8_t> ensemble_to_bytes(const Ensemble& ensemble) {
  std::vector<std::uint8_t> out(kEnsembleMagic, kEnsembleMagic + sizeof(kEnsembleMagic));
  put_u32(out, kEnsembleFormatVersion);
  put_u32(out, static_cast<std::uint32_t>(ensemble.size()));
  for (int i = 0; i < ensemble.size(); ++i) {
    const auto bytes = model_to_bytes(ensemble.member(i));
    put_u64(out, bytes.size());
    out.insert(out.end(), bytes.begin(), bytes.end());
  }
  put_u32(out, crc32(out.data(), out.size()));
  return out;
}

Ensemble ensemble_from_bytes(const std::uint8_t* data, std::size_t size) {
  std::vector<std::unique_ptr<DynamicsModel>> members;
  if (!is_ensemble_bytes(data, size)) {
    members.push_back(model_from_bytes(data, size));  // a model file: an ensemble of one
    return Ensemble(std::move(members));
  }
  constexpr std::size_t kHeader = 16;
  if (size < kHeader + 4)
    throw ModelFormatError(Reason::kTruncated, "truncated: an ensemble file of " +
                                                   std::to_string(size) +
                                                   " bytes is shorter than its header");
  const auto version = static_cast<std::uint32_t>(get_le(data + 8, 4));
  if (version != kEnsembleFormatVersion)
    throw ModelFormatError(Reason::kUnsupportedVersion,
                           "ensemble format version " + std::to_string(version) +
                               " (this build reads " + std::to_string(kEnsembleFormatVersion) +
                               ")");
  const auto count = static_cast<std::uint32_t>(get_le(data + 12, 4));
  if (count < 1 || count > static_cast<std::uint32_t>(kMaxMembers))
    throw ModelFormatError(Reason::kMalformed, "ensemble member count " + std::to_string(count) +
                                                   " is outside 1.." + std::to_string(kMaxMembers));
  // Walk the member sizes first: a file cut short is "truncated", not a checksum error.
  std::size_t pos = kHeader;
  std::vector<std::pair<std::size_t, std::size_t>> spans;
  for (std::uint32_t i = 0; i < count; ++i) {
    if (size - pos < 8)
      throw ModelFormatError(
          Reason::kTruncated,
          "truncated: the ensemble file ends before member " + std::to_string(i));
    const std::uint64_t n = get_le(data + pos, 8);
    pos += 8;
    if (n > size - pos)
      throw ModelFormatError(Reason::kTruncated, "truncated: ensemble member " + std::to_string(i) +
                                                     " announces " + std::to_string(n) +
                                                     " bytes, the file holds " +
                                                     std::to_string(size - pos));
    spans.emplace_back(pos, static_cast<std::size_t>(n));
    pos += static_cast<std::size_t>(n);
  }
  if (size - pos < 4)
    throw ModelFormatError(Reason::kTruncated,
                           "truncated: the ensemble file ends before its checksum");
  if (size - pos > 4)
    throw ModelFormatError(Reason::kMalformed, std::to_string(size - pos - 4) +
                                                   " bytes after the ensemble's last member");
  const auto stored = static_cast<std::uint32_t>(get_le(data + pos, 4));
  if (crc32(data, pos) != stored)
    throw ModelFormatError(Reason::kChecksumMismatch,
                           "ensemble checksum mismatch: the file is corrupted");
  for (std::size_t i = 0; i < spans.size(); ++i) {
    try {
      members.push_back(model_from_bytes(data + spans[i].first, spans[i].second));
    } catch (const ModelFormatError& e) {
      throw ModelFormatError(e.reason(),
                             "ensemble member " + std::to_string(i) + ": " + e.detail());
    }
  }
  try {
    return Ensemble(std::move(members));
  } catch (const std::invalid_argument& e) {
    throw ModelFormatError(Reason::kMalformed, e.what());
  }
}

void save_ensemble(const Ensemble& ensemble, const std::filesystem::path& path) {
  write_model_file(
      path, ensemble.size() == 1 ? model_to_bytes(ensemble.front()) : ensemble_to_bytes(ensemble));
}

Ensemble load_ensemble(const std::filesystem::path& path) {
  const auto bytes = read_model_file(path);
  try {
    return ensemble_from_bytes(bytes.data(), bytes.size());
  } catch (const ModelFormatError& e) {
    throw ModelFormatError(e.reason(), path.string() + ": " + e.detail());
  }
}

TrainingData bootstrap_rollouts(const TrainingData& data, const std::vector<std::int64_t>& held_out,
                                std::uint64_t seed, std::size_t count) {
  std::vector<std::int64_t> held(held_out);
  std::sort(held.begin(), held.end());
  // Sample columns of each training rollout, in data order; rollouts in first-seen order.
  std::vector<std::int64_t> ids;
  std::vector<std::vector<Eigen::Index>> columns;
  std::vector<Eigen::Index> held_columns;
  std::int64_t max_id = 0;
  for (Eigen::Index i = 0; i < data.size(); ++i) {
    const std::int64_t id = data.rollout_ids[static_cast<std::size_t>(i)];
    max_id = i == 0 ? id : std::max(max_id, id);
    if (std::binary_search(held.begin(), held.end(), id)) {
      held_columns.push_back(i);
      continue;
    }
    auto it = std::find(ids.begin(), ids.end(), id);
    if (it == ids.end()) {
      ids.push_back(id);
      columns.emplace_back();
      it = ids.end() - 1;
    }
    columns[static_cast<std::size_t>(it - ids.begin())].push_back(i);
  }
  if (ids.empty())
    throw std::invalid_argument("bootstrap: no training rollout outside the held-out ones");
  if (count == 0)
    count = ids.size();
  detail::SplitMix64 rng(core::splitmix64(seed ^ kBootstrapStream));
  std::vector<std::size_t> draws(count);
  Eigen::Index total = static_cast<Eigen::Index>(held_columns.size());
  for (auto& d : draws) {
    d = static_cast<std::size_t>(rng.below(ids.size()));
    total += static_cast<Eigen::Index>(columns[d].size());
  }
  // Source columns and rollout ids in output order: the draws, then the held-out rollouts.
  std::vector<Eigen::Index> source;
  source.reserve(static_cast<std::size_t>(total));
  TrainingData out;
  out.rollout_ids.reserve(static_cast<std::size_t>(total));
  for (std::size_t k = 0; k < draws.size(); ++k)
    for (Eigen::Index i : columns[draws[k]]) {
      source.push_back(i);
      out.rollout_ids.push_back(max_id + 1 + static_cast<std::int64_t>(k));
    }
  for (Eigen::Index i : held_columns) {
    source.push_back(i);
    out.rollout_ids.push_back(data.rollout_ids[static_cast<std::size_t>(i)]);
  }
  out.states = detail::gather(data.states, source);
  out.actions = detail::gather(data.actions, source);
  out.deltas = detail::gather(data.deltas, source);
  if (data.conditioning.size() > 0)
    out.conditioning = detail::gather(data.conditioning, source);
  if (!data.steps.empty())
    for (Eigen::Index i : source)
      out.steps.push_back(data.steps[static_cast<std::size_t>(i)]);
  return out;
}

EnsembleTrainResult train_ensemble(Ensemble& ensemble, const TrainingData& data,
                                   const TrainSettings& settings, bool bootstrap) {
  const auto t0 = std::chrono::steady_clock::now();
  if (static_cast<Eigen::Index>(data.rollout_ids.size()) != data.size())
    throw std::invalid_argument("train data: rollout_ids must have one id per sample");
  const RolloutSplit split = training_split(data.rollout_ids, settings);
  EnsembleTrainResult result;
  result.validation_rollouts = split.validation_rollouts;
  for (int m = 0; m < ensemble.size(); ++m) {
    TrainSettings s = settings;
    s.seed = settings.seed + static_cast<std::uint64_t>(m);
    s.validation_rollouts = split.validation_rollouts;
    if (split.validation_rollouts.empty())
      s.validation_fraction = 0.0;
    if (settings.on_epoch)
      s.on_epoch = [&settings, m](const EpochReport& r) {
        EpochReport with_member = r;
        with_member.member = m;
        settings.on_epoch(with_member);
      };
    if (bootstrap) {
      const TrainingData resampled = bootstrap_rollouts(data, split.validation_rollouts, s.seed);
      result.members.push_back(train(ensemble.member(m), resampled, s));
    } else {
      result.members.push_back(train(ensemble.member(m), data, s));
    }
  }
  result.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  return result;
}

}  // namespace roachlab::learning
