/// @file slurm_submit.h
/// @brief Submitting `ibatm slurm`'s scripts: `sbatch --parsable`, its job id back.
#pragma once

#include <string>
#include <vector>

namespace ibatm {

/// Runs `sbatch --parsable ARGS... SCRIPT` (sbatch from PATH, or $IBATM_SBATCH) and
/// returns the job id it prints (without a ";cluster" suffix).
/// @throw IoError naming the script when sbatch cannot run or refuses it.
std::string submitSbatch(const std::vector<std::string>& args, const std::string& script);

}  // namespace ibatm
