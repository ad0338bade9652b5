// `ibatm slurm EXPERIMENT.yaml [--tasks N] [--partition P] [--time T] [--cpus C] [--submit]`:
// writes (and submits) a Slurm job array over the experiment's shards and the job that
// collects them (experiments/cluster/slurm_script.h).
#include "core/errors.h"
#include "experiments/cluster/slurm_script.h"
#include "experiments/cluster/slurm_submit.h"
#include "experiments/commands.h"
#include "experiments/data_root.h"
#include "experiments/experiment.h"
#include "experiments/run/run_args.h"

#include <sys/stat.h>

#include <algorithm>
#include <filesystem>
#include <iostream>

namespace ibatm {

namespace {

namespace fs = std::filesystem;

const char* kSlurmUsage = R"(Usage: ibatm slurm EXPERIMENT.yaml [options]

Writes results/<experiment>/slurm/run.sbatch, a job array whose task I runs
`ibatm run EXPERIMENT --shard I/N`, and collect.sbatch, which runs `ibatm run
EXPERIMENT` after every task succeeded (metrics.csv, montage, plots, index.html,
provenance). Paths in them are absolute: the results folder must be on a filesystem
every node sees. A task that failed is resubmitted alone and resumes its share:
  sbatch --array=I,J results/<experiment>/slurm/run.sbatch    (or --submit --array I,J)

Options:
  --tasks N         array tasks, i.e. shards (default: 8, at most one per render)
  --partition P     the partition to run in (default: the cluster's)
  --time T          each task's time limit, as sbatch takes it (e.g. 30, 2:00:00)
  --cpus C          cores per task (default 1); a task's renders use them all
  --jobs N          renders at the same time in each task (default 1)
  --set KEY=VALUE, --only PATTERN, --data-root DIR, --out DIR, --no-plots
                    as for ibatm run; given to every task and to the collect job
  --submit          submit both (sbatch --parsable) and print the job ids; the
                    collect job depends on the array (afterok)
  --array LIST      with --submit: submit only these tasks (e.g. 2,5 to resubmit
                    failed ones), and a collect job after them
  --help            this text

Exit codes: 0 written (and submitted), 2 bad command line, 3 bad experiment,
4 unwritable folder or sbatch failed.
)";

void writeScript(const fs::path& path, const std::string& text)
{
    // Written in place (not through a temporary): a script is not a record.
    FILE* f = std::fopen(path.c_str(), "w");
    if (!f || std::fwrite(text.data(), 1, text.size(), f) != text.size() || std::fclose(f) != 0)
        throw IoError(path.string(), "cannot write the script");
    ::chmod(path.c_str(), 0755);
}

}  // namespace

int runSlurmCommand(const Args& args)
{
    SlurmJobOptions o;
    RunOptions shared;  // what every task's `ibatm run` is given, parsed as ibatm run parses it
    std::string experimentFile, array;
    int tasks = 0;
    bool submit = false;
    for (size_t i = 0; i < args.size(); ++i) {
        const std::string& a = args[i];
        auto next = [&](const char* what) -> const std::string& {
            if (i + 1 >= args.size()) throw UsageError(a + " expects " + what);
            return args[++i];
        };
        if (a == "--help" || a == "-h") {
            std::cout << kSlurmUsage;
            return kExitOk;
        } else if (a == "--tasks") {
            tasks = positiveOption(a, next("a number"));
        } else if (a == "--partition") {
            o.partition = next("a partition");
        } else if (a == "--time") {
            o.time = next("a time limit");
        } else if (a == "--cpus") {
            o.cpus = positiveOption(a, next("a number"));
        } else if (parseSharedRunOption(args, i, shared)) {  // --set --only --jobs --data-root --out --no-plots
        } else if (a == "--submit") {
            submit = true;
        } else if (a == "--array") {
            array = next("a list of task numbers");
            if (array.find_first_not_of("0123456789,-") != std::string::npos)
                throw UsageError("--array expects task numbers like 2,5 or 0-3, got \"" + array + "\"");
        } else if (!a.empty() && a[0] == '-') {
            throw UsageError("unknown option \"" + a + "\" for slurm; see ibatm slurm --help");
        } else if (experimentFile.empty()) {
            experimentFile = a;
        } else {
            throw UsageError("slurm takes one experiment file; got also \"" + a + "\"");
        }
    }
    if (experimentFile.empty()) throw UsageError("slurm needs an EXPERIMENT.yaml; see ibatm slurm --help");
    if (!array.empty() && !submit) throw UsageError("--array chooses the tasks to submit: give --submit too");
    o.overrides = shared.overrides;
    o.only = shared.only;
    o.jobs = shared.jobs;
    o.plots = shared.plots;
    const std::string& dataRoot = shared.dataRoot;
    const std::string& outRoot = shared.outRoot;

    // Resolved as `ibatm run` resolves them, then made absolute for the nodes.
    const ExperimentSpec spec = loadExperiment(experimentFile);
    const std::string repo = findRepositoryRoot(fs::path(experimentFile).parent_path().string());
    const fs::path out = !outRoot.empty() ? fs::path(outRoot) : !repo.empty() ? fs::path(repo) / "results" : fs::path("results");
    const DataRoot data = findDataRoot(dataRoot, experimentFile);
    o.experiment = spec.name;
    o.experimentFile = fs::absolute(experimentFile).lexically_normal().string();
    o.outRoot = fs::absolute(out).lexically_normal().string();
    o.dataRoot = data.dir.empty() ? "" : fs::absolute(data.dir).lexically_normal().string();
    o.ibatm = fs::read_symlink("/proc/self/exe").string();
    o.tasks = std::min<int>(tasks > 0 ? tasks : 8, int(std::max<size_t>(1, spec.variants.size())));
    if (tasks > o.tasks) std::cout << "note: " << spec.name << " has " << spec.variants.size() << " renders; " << o.tasks << " tasks\n";

    const SlurmScripts scripts = slurmScripts(o);
    const fs::path dir = fs::path(o.outRoot) / spec.name / "slurm";
    std::error_code ec;
    fs::create_directories(dir / "logs", ec);  // sbatch does not make its --output folder
    if (ec) throw IoError((dir / "logs").string(), "cannot create the folder: " + ec.message());
    writeScript(dir / "run.sbatch", scripts.array);
    writeScript(dir / "collect.sbatch", scripts.collect);
    std::cout << spec.name << ": " << spec.variants.size() << " renders in " << o.tasks << " tasks\n"
              << "  " << (dir / "run.sbatch").string() << "\n  " << (dir / "collect.sbatch").string() << "\n";
    if (!submit) {
        std::cout << "submit: id=$(sbatch --parsable " << (dir / "run.sbatch").string()
                  << ") && sbatch --dependency=afterok:$id " << (dir / "collect.sbatch").string() << "\n";
        return kExitOk;
    }
    std::vector<std::string> arrayArgs;
    if (!array.empty()) arrayArgs.push_back("--array=" + array);
    const std::string arrayId = submitSbatch(arrayArgs, (dir / "run.sbatch").string());
    const std::string collectId = submitSbatch({"--dependency=afterok:" + arrayId}, (dir / "collect.sbatch").string());
    std::cout << "array job " << arrayId << " (tasks " << (array.empty() ? "0-" + std::to_string(o.tasks - 1) : array)
              << "), collect job " << collectId << " (after the array succeeds)\n"
              << "logs: " << (dir / "logs").string() << "\n";
    if (!array.empty())
        std::cout << "note: a collect job of an earlier submission whose tasks failed waits for a dependency "
                     "that can no longer be met: scancel it\n";
    return kExitOk;
}

}  // namespace ibatm
