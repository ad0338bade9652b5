// provenance.json: the code, build, data and machine of the run, what each render's
// status is, and where the time went.
#include "experiments/run/report.h"

#include "core/checksum.h"
#include "experiments/cluster/shard_report.h"
#include "experiments/json_writer.h"
#include "experiments/stats_file.h"

#include <filesystem>
#include <map>

namespace ibatm {

void writeProvenanceReport(ReportContext& ctx)
{
    namespace fs = std::filesystem;
    const ExperimentSpec& spec = ctx.plan.spec;
    const RunExecution& run = ctx.run;
    // Paths relative to where ibatm ran, so provenance names no machine's folders.
    JsonWriter j;
    j.beginObject();
    j.field("experiment", spec.name).field("experiment_file", fs::proximate(spec.file).string());
    // The experiment file and its base file: what the variants' config hashes derive from.
    j.field("experiment_hash", fnv1a64(spec.baseInline ? spec.text : spec.text + "\n" + spec.baseText));
    j.field("base_file", (spec.baseFile.empty() ? std::string() : fs::proximate(spec.baseFile).string()));
    std::string sets;
    for (const auto& o : ctx.options.overrides) sets += (sets.empty() ? "" : " ") + o;
    j.field("overrides", sets).field("only", ctx.options.only).field("jobs", run.jobs);
    j.field("threads_per_render", run.threadsPerRender);
    j.key("data_root").beginObject();
    j.field("dir", fs::proximate(ctx.plan.dataRoot.dir).string()).field("source", ctx.plan.dataRoot.source).field("exists", ctx.plan.dataRoot.exists);
    j.endObject();
    j.key("git").beginObject().field("commit", ctx.git.commit).field("dirty", ctx.git.dirty).endObject();
    j.field("started", ctx.started).field("finished", utcNow()).field("wall_s", msSince(ctx.startTime) / 1e3);
    j.key("renders").beginObject();
    j.field("rendered", ctx.summary.rendered).field("copied", ctx.summary.copied).field("skipped", ctx.summary.skipped);
    j.field("failed", int(ctx.summary.failures.size()));
    j.field("batches", int(ctx.plan.batches.size()));
    j.endObject();
    // Busy times summed over threads: rendering, writing and metrics overlap.
    j.key("times_ms").beginObject();
    j.field("plan", ctx.planMs).field("render", run.renderMs).field("write", run.writeMs);
    j.field("metrics", run.metricsMs).field("render_and_write_wall", run.wallMs);
    j.field("writers", run.writers);
    j.key("reports").beginObject();  // wall times of the reports before this one
    for (const auto& [name, ms] : ctx.reportMs) j.field(name, ms);
    j.endObject();
    j.endObject();
    j.key("datasets").beginObject();
    std::map<std::string, std::string> datasets;
    for (const auto& r : run.records)
        if (r.valid && !r.datasetSource.empty()) datasets[r.datasetSource] = r.datasetChecksum;
    for (const auto& [source, checksum] : datasets) j.field(source, checksum);
    j.endObject();
    j.key("volumes_loaded").beginObject();
    for (const auto& l : run.loads) {
        j.key(l.stats.source).beginObject();
        j.field("dims", std::to_string(l.geometry.dims[0]) + "x" + std::to_string(l.geometry.dims[1]) + "x" +
                            std::to_string(l.geometry.dims[2]));
        j.field("window_lo", l.stats.windowLo).field("window_hi", l.stats.windowHi);
        j.field("load_ms", l.loadMs).field("gradient_ms", l.gradientMs);
        j.endObject();
    }
    j.endObject();
    std::vector<RecordOrigin> origins;  // the hosts and shards behind the table
    for (const auto& r : run.records)
        if (r.valid) origins.push_back(r.origin);
    writeShardListing(j, ctx.summary.outDir, origins);
    j.key("variants").beginObject();
    for (size_t i = 0; i < ctx.plan.renders.size(); ++i) {
        j.key(ctx.plan.renders[i].name()).beginObject();
        j.field("config_hash", ctx.plan.renders[i].hash).field("status", run.status[i]);
        j.endObject();
    }
    j.endObject();
    writeBuildAndMachine(j);
    j.endObject();
    writeTextAtomic((fs::path(ctx.summary.outDir) / "provenance.json").string(), j.str() + "\n");
}

}  // namespace ibatm
