// Umbrella header of roachlab_planning.
#pragma once

#include "roachlab/planning/baselines.hpp"
#include "roachlab/planning/closed_loop.hpp"
#include "roachlab/planning/controller.hpp"
#include "roachlab/planning/cost.hpp"
#include "roachlab/planning/critics.hpp"
#include "roachlab/planning/motion_model.hpp"
#include "roachlab/planning/mpc.hpp"
#include "roachlab/planning/paths.hpp"
#include "roachlab/planning/registry.hpp"
#include "roachlab/planning/rollout.hpp"
#include "roachlab/planning/runner.hpp"
#include "roachlab/planning/sampler.hpp"
