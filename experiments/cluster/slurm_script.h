/// @file slurm_script.h
/// @brief The two sbatch scripts of `ibatm slurm`: a job array whose task I runs
///        `ibatm run EXP --shard I/N`, and a collect job (`ibatm run EXP`, after the
///        array succeeds) that writes metrics.csv, the montage, plots and reports.
///
/// Every path in them is absolute and resolved when they are written (the executable,
/// the experiment, the results and data folders), so they run from any folder of any
/// node that sees the same filesystem; the shards and the collect job get the same
/// --set, --only and --data-root, which the config hashes depend on. Task I always
/// runs shard I of N (the array is 0..N-1 and N is written into the script), so a
/// failed task resubmitted alone (`sbatch --array=I run.sbatch`) redoes exactly its
/// own share and keeps what it had finished.
#pragma once

#include <string>
#include <vector>

namespace ibatm {

struct SlurmJobOptions {
    std::string experiment;      ///< the experiment's name (job names, log names)
    std::string experimentFile;  ///< absolute
    std::string ibatm;           ///< the ibatm executable, absolute
    std::string outRoot;         ///< the parent of <experiment>/, absolute
    std::string dataRoot;        ///< absolute; "" = none found (fallback volumes)
    std::vector<std::string> overrides;  ///< --set KEY=VALUE
    std::string only;            ///< --only PATTERN ("" = all)
    int tasks = 4;               ///< array tasks = shards
    int cpus = 1;                ///< --cpus-per-task; each task renders on these
    int jobs = 1;                ///< --jobs of each task
    std::string partition;       ///< "" = the cluster's default
    std::string time;            ///< --time of each task ("" = the partition's default)
    bool plots = true;           ///< the collect job runs the plot script
};

struct SlurmScripts {
    std::string array;    ///< run.sbatch
    std::string collect;  ///< collect.sbatch
};

/// Writes the scripts' text; logs go to <outRoot>/<experiment>/slurm/logs/.
/// @throw UsageError for a partition or time that cannot go into a script.
SlurmScripts slurmScripts(const SlurmJobOptions& options);

/// `text` quoted for bash (single quotes).
std::string shellQuote(const std::string& text);

}  // namespace ibatm
