// Umbrella header of roachlab_learning.
#pragma once

#include "roachlab/learning/folded.hpp"
#include "roachlab/learning/model.hpp"
#include "roachlab/learning/model_io.hpp"
#include "roachlab/learning/normalizer.hpp"
#include "roachlab/learning/training.hpp"
#include "roachlab/learning/types.hpp"
