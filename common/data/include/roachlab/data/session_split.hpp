// Split of a data set by recording session IN TIME (issue 17): train on each terrain's earlier
// sessions, test on its later ones. A random split of rollouts puts rollouts of one session (one
// battery charge, one floor patch, minutes apart) on both sides and flatters every model; the
// project is judged on sessions recorded later, which this split imitates.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "roachlab/data/dataset.hpp"

namespace roachlab::data {

// The session of a rollout: its name up to the first '/' (the lab logs name rollouts
// "<terrain>_<yyyy_mm_dd_hh_mm_ss>/<index>", so sessions sort by name in time order); the whole
// name when it has no '/'; "" when the rollout has no name.
std::string session_of(const Dataset& ds, std::int32_t rollout);

struct SessionSplit {
  std::vector<std::int32_t> train, test;                   // rollout ids, ascending
  std::vector<std::string> train_sessions, test_sessions;  // in name order
};

// For each terrain label (ds.terrain of a rollout's first row), its sessions in name order; the
// latest are held out, one by one, until they hold at least `held_out_fraction` of the label's
// rollouts, always keeping the earliest session for training. Throws std::invalid_argument when
// a rollout has no name, a label has fewer than 2 sessions, or the fraction is not in (0, 1).
SessionSplit split_by_session_time(const Dataset& ds, double held_out_fraction);

}  // namespace roachlab::data
