#include "roachlab/data/transfer.hpp"

#include <map>
#include <memory>
#include <set>
#include <stdexcept>

#include "roachlab/data/evaluation.hpp"
#include "roachlab/data/training_data.hpp"
#include "roachlab/learning/model.hpp"
#include "roachlab/learning/training.hpp"

namespace roachlab::data {

TransferResult transfer_ratios(const Dataset& ds, const std::vector<std::int32_t>& labels,
                               const std::function<std::string(std::int32_t)>& session_of,
                               const TransferSettings& o) {
  if (o.k < 1 || o.epochs < 1 || labels.empty())
    throw std::invalid_argument("transfer_ratios: need k >= 1, epochs >= 1 and some labels");
  TransferResult out;
  out.labels = labels;
  const std::size_t n = labels.size();
  std::vector<std::vector<std::int32_t>> train_ids(n), test_ids(n);
  for (std::size_t a = 0; a < n; ++a) {
    // Sessions of this label, in name order (deterministic), and their rollouts.
    std::map<std::string, std::vector<std::int32_t>> sessions;
    for (const RolloutRange& r : rollout_ranges(ds))
      if (ds.terrain[r.begin] == labels[a])
        sessions[session_of(r.id)].push_back(r.id);
    if (sessions.size() < 2)
      throw std::invalid_argument("transfer_ratios: label " + std::to_string(labels[a]) +
                                  " has fewer than 2 sessions");
    std::vector<std::int64_t> index;
    for (std::size_t i = 0; i < sessions.size(); ++i)
      index.push_back(static_cast<std::int64_t>(i));
    const learning::RolloutSplit split =
        learning::split_by_rollout(index, o.held_out_fraction, o.seed + 7919 * a);
    const std::set<std::int64_t> held(split.validation_rollouts.begin(),
                                      split.validation_rollouts.end());
    std::int64_t i = 0;
    for (const auto& [name, ids] : sessions) {
      auto& list = held.count(i++) ? test_ids[a] : train_ids[a];
      list.insert(list.end(), ids.begin(), ids.end());
    }
    out.train_rollouts.push_back(train_ids[a].size());
    out.test_rollouts.push_back(test_ids[a].size());
    out.train_sessions.push_back(sessions.size() - held.size());
    out.test_sessions.push_back(held.size());
  }

  const learning::Matrix none = conditioning_matrix(ds, Conditioning::kNone);
  EvaluationSettings es;
  es.horizons = {o.k};
  out.error.assign(n, std::vector<double>(n, 0.0));
  for (std::size_t a = 0; a < n; ++a) {
    learning::PlainModelSettings ps;
    ps.hidden = o.hidden;
    ps.seed = o.seed + a;
    learning::PlainModel model(ps);
    learning::TrainSettings ts;
    ts.epochs = o.epochs;
    ts.seed = o.seed + a;
    ts.threads = o.threads;
    ts.validation_fraction = 0.0;  // the held-out sessions are evaluated below, never trained on
    learning::train(model, to_training_data(select_rollouts(ds, train_ids[a]), Conditioning::kNone),
                    ts);
    const StepPredictor predictor = model_predictor(model, 1);
    for (std::size_t b = 0; b < n; ++b) {
      const Evaluation e = evaluate("transfer", predictor, ds, none, test_ids[b], es);
      const HorizonError& h = e.at(o.k);
      if (h.starts == 0)
        throw std::invalid_argument("transfer_ratios: no " + std::to_string(o.k) +
                                    "-step chain in the held-out sessions of label " +
                                    std::to_string(labels[b]));
      out.error[a][b] = h[Metric::kPosition];
    }
  }
  out.ratio.assign(n, std::vector<double>(n, 0.0));
  for (std::size_t a = 0; a < n; ++a)
    for (std::size_t b = 0; b < n; ++b)
      out.ratio[a][b] = out.error[a][b] / out.error[b][b];
  return out;
}

}  // namespace roachlab::data
