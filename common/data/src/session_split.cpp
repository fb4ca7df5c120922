#include "roachlab/data/session_split.hpp"

#include <algorithm>
#include <map>
#include <stdexcept>

namespace roachlab::data {

std::string session_of(const Dataset& ds, std::int32_t rollout) {
  const auto it = ds.info.rollout_names.find(rollout);
  if (it == ds.info.rollout_names.end())
    return {};
  return it->second.substr(0, it->second.find('/'));
}

SessionSplit split_by_session_time(const Dataset& ds, double held_out_fraction) {
  if (!(held_out_fraction > 0.0 && held_out_fraction < 1.0))
    throw std::invalid_argument("split_by_session_time: the held-out fraction must be in (0, 1)");
  // label -> session -> rollouts (std::map: sessions in name order)
  std::map<std::int32_t, std::map<std::string, std::vector<std::int32_t>>> by_label;
  for (const RolloutRange& r : rollout_ranges(ds)) {
    const std::string session = session_of(ds, r.id);
    if (session.empty())
      throw std::invalid_argument("split_by_session_time: rollout " + std::to_string(r.id) +
                                  " has no name, so no session");
    by_label[ds.terrain[r.begin]][session].push_back(r.id);
  }
  SessionSplit out;
  for (const auto& [label, sessions] : by_label) {
    if (sessions.size() < 2)
      throw std::invalid_argument("split_by_session_time: terrain label " + std::to_string(label) +
                                  " has fewer than 2 sessions");
    std::size_t total = 0;
    for (const auto& [name, ids] : sessions)
      total += ids.size();
    std::size_t held = 0;
    auto cut = sessions.end();  // sessions from `cut` on are held out
    while (std::prev(cut) != sessions.begin() &&
           static_cast<double>(held) < held_out_fraction * static_cast<double>(total)) {
      --cut;
      held += cut->second.size();
    }
    for (auto it = sessions.begin(); it != sessions.end(); ++it) {
      const bool test = cut != sessions.end() && it->first >= cut->first;
      (test ? out.test_sessions : out.train_sessions).push_back(it->first);
      auto& ids = test ? out.test : out.train;
      ids.insert(ids.end(), it->second.begin(), it->second.end());
    }
  }
  std::sort(out.train.begin(), out.train.end());
  std::sort(out.test.begin(), out.test.end());
  return out;
}

}  // namespace roachlab::data
