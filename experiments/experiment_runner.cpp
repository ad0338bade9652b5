// `ibatm run`: plan (run/run_plan.h), execute (run/run_executor.h), report (run/report.h).
#include "experiments/experiment_runner.h"

#include "experiments/cluster/experiment_lock.h"
#include "experiments/cluster/shard_plan.h"
#include "experiments/cluster/shard_report.h"
#include "experiments/run/report.h"
#include "experiments/run/run_executor.h"
#include "experiments/run/run_plan.h"
#include "experiments/run/run_temporaries.h"

#include <fnmatch.h>

#include <algorithm>
#include <filesystem>
#include <iostream>

namespace ibatm {

bool matchesPattern(const std::string& name, const std::string& pattern)
{
    return ::fnmatch(pattern.c_str(), name.c_str(), 0) == 0;
}

RunSummary runExperiment(const RunOptions& options)
{
    std::ostream& out = options.out ? *options.out : std::cout;
    const std::string started = utcNow();
    const auto t0 = RunClock::now();
    RunSummary summary;

    // --- the plan: every config checked before anything renders -----------------------
    RunPlan plan = planRun(options);
    summary.outDir = plan.outDir;
    out << "ibatm run: " << plan.spec.name << " (" << plan.renders.size() << " renders) -> " << summary.outDir << "\n";
    out << "data root: " << (plan.dataRoot.dir.empty() ? "<none>" : plan.dataRoot.dir) << " (" << plan.dataRoot.source
        << (plan.dataRoot.exists ? ")" : ", missing: data: volumes fall back to the built-in volume)") << "\n";
    for (const auto& n : plan.notes) out << "note: " << n << "\n";

    std::filesystem::create_directories(summary.outDir);
    const ExperimentLock runLock(summary.outDir, options.shard);
    if (options.shard) keepShard(plan, *options.shard);  // before the records are read: the split ignores them
    else removeStaleTemporaries(summary.outDir);         // a shard's peers may be writing theirs
    checkUpToDate(plan, options.force);
    groupBatches(plan);
    const double planMs = msSince(t0);
    summary.skipped = int(plan.count(PlannedRender::Action::UpToDate));
    if (summary.skipped > 0) out << summary.skipped << " renders up to date (same config hash), skipped\n";

    // --- render, write, metrics (the plot script loads meanwhile) ------------------------
    PlotJobs plots(plan.spec, summary.outDir, options.plots && !options.shard);
    RenderImages images(plan, plan.spec.compareHdr);
    // The writers scale the montage's panels unless a montage with its inputs is there
    // (the same one, most likely: then OpenImageIO is never loaded).
    std::error_code ec;
    const bool montagePanels = plan.spec.montage.enabled && !options.shard &&
                               !(std::filesystem::exists(std::filesystem::path(summary.outDir) / "montage.png", ec) &&
                                 std::filesystem::exists(montageInputsFile(summary.outDir), ec));
    RunExecution run = executeRun(plan, options, images, out, montagePanels);
    summary.rendered = int(std::count(run.status.begin(), run.status.end(), "rendered"));
    summary.copied = int(std::count(run.status.begin(), run.status.end(), "copied"));
    summary.failures = run.failures;

    if (options.shard) {  // the tables are the plain run's, from every shard's records
        ShardRunCounts counts{0, summary.rendered, summary.copied, 0, int(summary.failures.size())};
        for (const PlannedRender& p : plan.renders) {
            counts.assigned += p.selected;
            counts.skipped += p.selected && p.action == PlannedRender::Action::UpToDate;
        }
        writeShardReport(summary.outDir, *options.shard, counts, started, utcNow());
        summary.skipped = counts.skipped;
        summary.failed = counts.failed;
        out << plan.spec.name << " shard " << options.shard->text() << ": " << counts.assigned << " of "
            << plan.renders.size() << " renders: " << summary.rendered << " rendered, " << summary.copied << " copied, "
            << summary.failed << " failed in " << formatDuration(msSince(t0) / 1e3) << "\n";
        return summary;
    }

    // --- reports ------------------------------------------------------------------------
    ReportContext ctx{plan, options, run, images, summary, out, started, t0, planMs,
                      gitState(plan.repo.empty() ? sourceDir() : plan.repo), plan.notes, "", "", "", &plots, {}, {}};
    for (size_t i = 0; i < plan.renders.size(); ++i)
        if (run.records[i].valid && !run.records[i].note.empty()) ctx.notes.insert(run.records[i].note);
    for (const Report& report : standardReports()) {
        const auto t = RunClock::now();
        report.write(ctx);
        ctx.reportMs.emplace_back(report.name, msSince(t));
    }

    summary.failed = int(summary.failures.size());
    summary.notes.insert(summary.notes.begin(), ctx.notes.begin(), ctx.notes.end());
    out << plan.spec.name << ": " << summary.rendered << " rendered, " << summary.copied << " copied, "
        << summary.skipped << " up to date, " << summary.failed << " failed in " << formatDuration(msSince(t0) / 1e3)
        << " -> " << summary.outDir << "\n";
    return summary;
}

}  // namespace ibatm
