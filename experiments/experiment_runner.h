/// @file experiment_runner.h
/// @brief `ibatm run`: renders an experiment's variants in-process into
///        results/<experiment>/ so that an interrupted run loses nothing.
///
/// Layout of results/<experiment>/:
///   <variant>/config.resolved.yaml, out.exr, out.png, metrics.json   one folder each
///   metrics.csv      one row per render (references first), rebuilt from the records
///   montage.png      the labelled panels (montage.h)
///   plots/*.png      experiments/plot_experiment.py, when the experiment asks
///   index.html       panels, plots and table
///   provenance.json  git commit + dirty flag, config hashes, dataset checksums,
///                    libraries, compiler and flags, machine, threads, times
///
/// Runs that lose nothing:
/// - every file is written to a temporary name and renamed into place;
/// - `metrics.json` is written last and carries the config hash (FNV-1a of the resolved
///   config and the volume section), so a variant whose record has the current hash and
///   whose images exist is skipped on the next run: an interrupted sweep resumes, and a
///   changed key re-renders exactly the variants it touches;
/// - metrics.csv is regenerated whole from the records, so it never has a duplicate or
///   half-written row;
/// - a variant that fails is reported and the others still run (exit code 6);
/// - renders with the same hash are done once and copied (e.g. every weight-0 point of a
///   sweep is the same DVR image);
/// - a lock file stops a second run of the same experiment from writing at the same time.
///
/// The parts, in experiments/run/: the plan (run_plan.h: every render, its hash, whether
/// it is up to date or a copy, and the batches that share a volume and a walk of the
/// rays), the executor (run_executor.h: renders batch N + 1 while writer threads write
/// batch N and its metrics), and the reports (report.h: metrics.csv, montage, plots,
/// provenance.json, index.html).
///
/// Volumes are cached across variants by their volume section, with gradients computed
/// once when any variant needs them, and dropped after the last variant that uses them;
/// so are the measures bound to them (experiments/bound_measures.h): a sweep over
/// local_variance's weight binds its variance field once.
#pragma once

#include <iosfwd>
#include <string>
#include <vector>

namespace ibatm {

struct RunOptions {
    std::string experimentFile;
    std::vector<std::string> overrides;  ///< --set KEY=VALUE, applied to every render, last
    std::string only;                    ///< glob on variant names ("" = all)
    int jobs = 1;                        ///< variants rendered at the same time
    std::string dataRoot;                ///< --data-root ("" = IBATM_DATA or the default)
    std::string outRoot;                 ///< parent of <experiment>/ ("" = <repo>/results)
    bool force = false;                  ///< re-render even when up to date
    bool plots = true;                   ///< run the plot script when the experiment asks
    bool progressBar = false;            ///< a \r progress bar (on a terminal) vs plain lines
    std::ostream* out = nullptr;         ///< progress and notes (nullptr = std::cout)
};

struct RunSummary {
    std::string outDir;
    int rendered = 0;  ///< rendered in this run
    int copied = 0;    ///< identical config as another render: files copied
    int skipped = 0;   ///< up to date from an earlier run
    int failed = 0;
    std::vector<std::string> failures;  ///< "name: message"
    std::vector<std::string> notes;     ///< fallback volumes used, montage warnings
};

/// Runs the experiment. Config errors (the experiment file, a variant's keys) throw
/// before anything is rendered; failures of single variants are counted in the summary.
RunSummary runExperiment(const RunOptions& options);

/// Shell-style glob (`*`, `?`, `[...]`) on a variant name.
bool matchesPattern(const std::string& name, const std::string& pattern);

}  // namespace ibatm
