/// @file run_temporaries.h
/// @brief The temporaries a killed `ibatm run` left (the run's lock is
///        experiments/cluster/experiment_lock.h).
#pragma once

#include <string>

namespace ibatm {

/// Removes temporaries a killed run left behind (hidden `.NAME.tmp.PID` files) under `dir`.
void removeStaleTemporaries(const std::string& dir);

}  // namespace ibatm
