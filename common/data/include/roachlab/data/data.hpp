// Umbrella header of roachlab_data.
#pragma once

#include "roachlab/data/calibration.hpp"
#include "roachlab/data/collection.hpp"
#include "roachlab/data/dataset.hpp"
#include "roachlab/data/evaluation.hpp"
#include "roachlab/data/lab_import.hpp"
#include "roachlab/data/session_split.hpp"
#include "roachlab/data/training_data.hpp"
#include "roachlab/data/transfer.hpp"
