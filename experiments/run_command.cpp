// `ibatm run EXPERIMENT.yaml [--set K=V]... [--only PATTERN] [--jobs N] [--data-root DIR]`:
// the command-line front of experiment_runner.h.
#include "core/errors.h"
#include "experiments/commands.h"
#include "experiments/experiment_runner.h"
#include "experiments/run/run_args.h"

#include <unistd.h>

#include <iostream>

namespace ibatm {

namespace {

const char* kRunUsage = R"(Usage: ibatm run EXPERIMENT.yaml [options]

Renders every variant of an experiment (configs/paper/, configs/ablations/) in-process
into results/<experiment>/: per variant its config.resolved.yaml, out.exr, out.png and
metrics.json; metrics.csv, montage.png, plots/, index.html and provenance.json.
Variants already rendered with the same config hash are skipped, so a rerun resumes an
interrupted one; montage.png and each plot are drawn again only when their inputs (the
images, metrics.csv without its times, the options) changed.

Options:
  --set KEY=VALUE   override a key of every render (dotted; VALUE is YAML); applied
                    after the variants' own keys; may repeat
  --only PATTERN    render only variants whose name matches the glob (and their
                    references); the table keeps the other finished variants
  --jobs N          variants rendered at the same time (default 1); each render gets
                    cores / N threads; images do not change
  --data-root DIR   where `data:` volume paths point (default: $IBATM_DATA, else
                    ../shared/data beside the repository); a missing file renders the
                    experiment's fallback volume, with a note
  --out DIR         parent of <experiment>/ (default: results/ of the repository)
  --shard I/N       render only shard I (0..N-1) of N: a share of the variants balanced
                    by their planned cost, with the references it compares with; writes
                    only its records and shards/I-of-N.json. Shards run at the same time
                    (on one machine or many, over a shared folder); a plain run afterwards
                    renders nothing and writes the tables and reports. `--shard slurm`
                    takes I and N from a Slurm job array (see ibatm slurm --help)
  --force           render every selected variant again
  --no-plots        skip the plot script
  --help            this text

Exit codes: 0 all renders written, 6 some variants failed (the others are written),
2 bad command line, 3 bad experiment or config key (nothing rendered), 4 unreadable
input or unwritable results folder.
)";

}  // namespace

int runRunCommand(const Args& args)
{
    RunOptions opt;
    for (size_t i = 0; i < args.size(); ++i) {
        const std::string& a = args[i];
        auto next = [&](const char* what) -> const std::string& {
            if (i + 1 >= args.size()) throw UsageError(a + " expects " + what);
            return args[++i];
        };
        if (a == "--help" || a == "-h") {
            std::cout << kRunUsage;
            return kExitOk;
        } else if (parseSharedRunOption(args, i, opt)) {  // --set --only --jobs --data-root --out --no-plots
        } else if (a == "--shard") {
            opt.shard = parseShard(next("I/N or slurm"));  // experiments/cluster/shard.h
        } else if (a == "--force") {
            opt.force = true;
        } else if (!a.empty() && a[0] == '-') {
            throw UsageError("unknown option \"" + a + "\" for run; see ibatm run --help");
        } else if (opt.experimentFile.empty()) {
            opt.experimentFile = a;
        } else {
            throw UsageError("run takes one experiment file; got also \"" + a + "\"");
        }
    }
    if (opt.experimentFile.empty()) throw UsageError("run needs an EXPERIMENT.yaml; see ibatm run --help");
    opt.progressBar = ::isatty(STDOUT_FILENO) != 0;

    const RunSummary s = runExperiment(opt);
    for (const auto& n : s.notes) std::cout << "note: " << n << "\n";
    if (s.failed > 0) {
        std::cerr << "ibatm: " << s.failed << " failed:\n";
        for (const auto& f : s.failures) std::cerr << "  " << f << "\n";
        return kExitPartial;
    }
    return kExitOk;
}

}  // namespace ibatm
