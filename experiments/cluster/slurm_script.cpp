#include "experiments/cluster/slurm_script.h"

#include "core/errors.h"

#include <filesystem>

namespace ibatm {

namespace {

namespace fs = std::filesystem;

/// A value for an #SBATCH line: no spaces, quotes or line breaks (it is not quoted there).
std::string sbatchValue(const std::string& option, const std::string& value)
{
    const bool fine = !value.empty() && value.find_first_not_of("abcdefghijklmnopqrstuvwxyzABCDEFGHIJKLMNOPQRSTUVWXYZ"
                                                                "0123456789_-.:,+@") == std::string::npos;
    if (!fine) throw UsageError(option + " \"" + value + "\" is not a value Slurm takes");
    return value;
}

/// The ibatm run arguments the shards and the collect job share.
std::string runArguments(const SlurmJobOptions& o)
{
    std::string a = shellQuote(o.experimentFile) + " \\\n    --out " + shellQuote(o.outRoot);
    if (!o.dataRoot.empty()) a += " --data-root " + shellQuote(o.dataRoot);
    for (const auto& s : o.overrides) a += " \\\n    --set " + shellQuote(s);
    if (!o.only.empty()) a += " --only " + shellQuote(o.only);
    return a;
}

std::string header(const SlurmJobOptions& o, const std::string& jobName, const std::string& log)
{
    std::string h = "#SBATCH --job-name=" + sbatchValue("the job name", jobName) + "\n";
    h += "#SBATCH --cpus-per-task=" + std::to_string(o.cpus) + "\n";
    if (!o.partition.empty()) h += "#SBATCH --partition=" + sbatchValue("--partition", o.partition) + "\n";
    if (!o.time.empty()) h += "#SBATCH --time=" + sbatchValue("--time", o.time) + "\n";
    // #SBATCH lines are not expanded by a shell: the path goes in as it is.
    if (log.find_first_of(" \t\n\"'") != std::string::npos)
        throw UsageError("the log folder " + log + " has a space or quote, which an #SBATCH line cannot hold");
    h += "#SBATCH --output=" + log + "\n";
    return h;
}

}  // namespace

std::string shellQuote(const std::string& text)
{
    std::string q = "'";
    for (const char c : text) q += c == '\'' ? std::string("'\\''") : std::string(1, c);
    return q + "'";
}

SlurmScripts slurmScripts(const SlurmJobOptions& o)
{
    if (o.tasks < 1) throw UsageError("--tasks must be at least 1");
    const fs::path dir = fs::path(o.outRoot) / o.experiment / "slurm";
    const std::string logs = (dir / "logs").string();
    const std::string n = std::to_string(o.tasks);
    const std::string name = "ibatm-" + o.experiment;
    SlurmScripts s;
    s.array = "#!/bin/bash\n"
              "# Shard $SLURM_ARRAY_TASK_ID of " + n + " of the experiment " + o.experiment + ", written by `ibatm slurm`.\n"
              "# Each task renders its share and writes only its records; collect.sbatch then writes the tables.\n"
              "# A failed task resubmitted alone resumes its share: sbatch --array=I,J " + (dir / "run.sbatch").string() + "\n" +
              header(o, name, logs + "/run_%A_%a.out") +
              "#SBATCH --array=0-" + std::to_string(o.tasks - 1) + "\n"
              "set -euo pipefail\n"
              "exec " + shellQuote(o.ibatm) + " run " + runArguments(o) + " \\\n"
              "    --shard \"$SLURM_ARRAY_TASK_ID/" + n + "\" --jobs " + std::to_string(o.jobs) + "\n";
    s.collect = "#!/bin/bash\n"
                "# Collects the " + n + " shards of the experiment " + o.experiment + ", written by `ibatm slurm`:\n"
                "# renders nothing that the shards finished; writes metrics.csv, montage, plots, index.html, provenance.\n" +
                header(o, name + "-collect", logs + "/collect_%j.out") +
                "set -euo pipefail\n"
                "exec " + shellQuote(o.ibatm) + " run " + runArguments(o) + " --jobs " + std::to_string(o.jobs) +
                (o.plots ? "" : " --no-plots") + "\n";
    return s;
}

}  // namespace ibatm
