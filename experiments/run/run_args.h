/// @file run_args.h
/// @brief The command-line options `ibatm run` and `ibatm slurm` share, read into
///        RunOptions: --set KEY=VALUE (or --set=KEY=VALUE), --only PATTERN, --jobs N,
///        --data-root DIR, --out DIR, --no-plots.
#pragma once

#include "experiments/commands.h"
#include "experiments/experiment_runner.h"

#include <cstddef>
#include <string>

namespace ibatm {

/// Reads args[i] when it is one of the shared options, and its value (i then points at
/// the value). @return false (i unchanged) for any other argument.
/// @throw UsageError for a missing or bad value.
bool parseSharedRunOption(const Args& args, size_t& i, RunOptions& options);

/// A positive integer of at most 6 digits. @throw UsageError naming the option.
int positiveOption(const std::string& option, const std::string& n);

}  // namespace ibatm
