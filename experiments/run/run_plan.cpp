#include "experiments/run/run_plan.h"

#include "core/batch_render.h"
#include "core/checksum.h"
#include "core/render_config.h"
#include "experiments/provenance.h"
#include "experiments/run/run_text.h"
#include "measures/register_builtin.h"

#include <algorithm>
#include <filesystem>

namespace ibatm {

namespace {

namespace fs = std::filesystem;

std::string paramText(const YAML::Node& v)
{
    if (v.IsScalar()) return v.Scalar();
    YAML::Emitter e;
    e.SetMapFormat(YAML::Flow);
    e.SetSeqFormat(YAML::Flow);
    e << v;
    return e.c_str();
}

/// Bytes of the RGBA float image a render returns.
size_t imageBytes(const RenderSettings& s)
{
    return size_t(s.camera.width) * size_t(s.camera.height) * 4 * sizeof(float);
}

}  // namespace

size_t RunPlan::count(PlannedRender::Action a) const
{
    return size_t(std::count_if(renders.begin(), renders.end(), [&](const PlannedRender& r) { return r.action == a; }));
}

RunPlan planRun(const RunOptions& options)
{
    RunPlan plan;
    plan.spec = loadExperiment(options.experimentFile);
    const ExperimentSpec& spec = plan.spec;
    plan.dataRoot = findDataRoot(options.dataRoot, options.experimentFile);
    plan.repo = findRepositoryRoot(fs::path(options.experimentFile).parent_path().string());
    const fs::path outRoot = !options.outRoot.empty() ? fs::path(options.outRoot)
                             : !plan.repo.empty()     ? fs::path(plan.repo) / "results"
                                                      : fs::path("results");
    plan.outDir = (outRoot / spec.name).string();

    // Measure plugins named by any variant (`plugins:`, relative to the experiment's
    // base) join the built-ins and IBATM_PLUGIN_PATH's, as for `ibatm render`.
    std::vector<VariantConfig> configs;
    std::vector<std::string> plugins;
    for (const auto& v : spec.variants) {
        configs.push_back(buildVariantConfig(spec, v, options.overrides, plan.dataRoot));
        ParamDict dict(configs.back().root, configs.back().origin);
        for (const auto& lib : dict.getStrings("plugins", {}))
            plugins.push_back(fs::path(lib).is_absolute() ? lib : (fs::path(spec.baseDir) / lib).string());
    }
    plan.registry = measureRegistryWithPlugins(plugins);
    for (size_t i = 0; i < spec.variants.size(); ++i) {
        const VariantSpec& v = spec.variants[i];
        const VariantConfig& vc = configs[i];
        PlannedRender p;
        p.variant = &v;
        p.origin = vc.origin;
        p.note = vc.note;
        ParamDict dict(vc.root, vc.origin);
        p.settings = parseRenderSettings(dict, plan.registry);
        dict.getStrings("plugins", {});  // loaded above; kept in the resolved config
        if (!dict.has("volume")) throw dict.error("volume", "is required (a path or a generator)");
        dict.markRead("volume");
        dict.checkUnused({"volume"});
        p.resolved = dict.resolved();
        p.volumeNode = vc.root["volume"];
        p.volumeKey = emitYaml(p.volumeNode) + "\nbase: " + spec.baseDir;
        p.hash = fnv1a64(emitYaml(p.resolved) + "\n" + p.volumeKey + "\nexecutable: " + executableChecksum());
        p.dir = (fs::path(plan.outDir) / v.name).string();
        p.cost = double(p.settings.camera.width) * double(p.settings.camera.height) / p.settings.sampling.step;
        for (const auto& a : v.assignments) p.params[a.key] = paramText(a.value);
        plan.byName[v.name] = plan.renders.size();
        if (!p.note.empty()) plan.notes.insert(p.note);
        plan.renders.push_back(std::move(p));
    }
    for (auto& p : plan.renders)
        if (!p.variant->reference.empty()) plan.renders[plan.byName.at(p.variant->reference)].referenced = true;

    // --only: the matching renders and the references their metrics need.
    if (!options.only.empty()) {
        for (auto& p : plan.renders) p.selected = false;
        for (auto& p : plan.renders)
            if (matchesPattern(p.name(), options.only)) {
                p.selected = true;
                if (!p.variant->reference.empty()) plan.renders[plan.byName.at(p.variant->reference)].selected = true;
            }
        if (std::none_of(plan.renders.begin(), plan.renders.end(), [](const PlannedRender& p) { return p.selected; }))
            throw UsageError("--only " + options.only + " matches no variant of " + spec.name);
    }
    for (auto& p : plan.renders) p.action = p.selected ? PlannedRender::Action::Render : PlannedRender::Action::NotSelected;
    return plan;
}

void checkUpToDate(RunPlan& plan, bool force)
{
    using Action = PlannedRender::Action;
    std::map<std::string, size_t> doneByHash;  // a finished (or first planned) render of each hash
    for (size_t i = 0; i < plan.renders.size(); ++i) {
        PlannedRender& p = plan.renders[i];
        if (force) break;
        Record r = readRecord(p.dir);
        const bool filesThere = fs::exists(fs::path(p.dir) / "out.exr") && fs::exists(fs::path(p.dir) / "out.png");
        if (r.valid && r.hash == p.hash && filesThere) {
            p.record = std::move(r);
            p.action = Action::UpToDate;
            doneByHash.emplace(p.hash, i);
        }
    }
    std::map<std::string, size_t> firstOfHash;
    for (size_t i = 0; i < plan.renders.size(); ++i) {
        PlannedRender& p = plan.renders[i];
        if (p.action != Action::Render) continue;
        if (const auto d = doneByHash.find(p.hash); d != doneByHash.end()) {
            p.action = Action::Copy;
            p.copyOf = d->second;
        } else if (const auto f = firstOfHash.find(p.hash); f != firstOfHash.end()) {
            p.action = Action::Copy;
            p.copyOf = f->second;
        } else {
            firstOfHash[p.hash] = i;
        }
    }
}

void groupBatches(RunPlan& plan, size_t maxBatchBytes)
{
    plan.batches.clear();
    std::vector<size_t> order;
    for (size_t i = 0; i < plan.renders.size(); ++i) {
        plan.renders[i].batch = -1;
        if (plan.renders[i].action == PlannedRender::Action::Render) order.push_back(i);
    }
    // Referenced renders first (metrics need them), then grouped by volume so each loads once.
    std::stable_sort(order.begin(), order.end(), [&](size_t a, size_t b) {
        const PlannedRender &pa = plan.renders[a], &pb = plan.renders[b];
        if (pa.referenced != pb.referenced) return pa.referenced;
        return pa.volumeKey < pb.volumeKey;
    });
    std::vector<size_t> bytes;  // per batch
    for (size_t i : order) {
        PlannedRender& p = plan.renders[i];
        const size_t need = imageBytes(p.settings);
        int chosen = -1;
        for (size_t b = 0; b < plan.batches.size() && chosen < 0; ++b) {
            const PlannedBatch& batch = plan.batches[b];
            if (batch.volumeKey != p.volumeKey) continue;
            if (bytes[b] + need > maxBatchBytes) continue;
            if (sharesWalk(plan.renders[batch.renders.front()].settings, p.settings)) chosen = int(b);
        }
        if (chosen < 0) {
            chosen = int(plan.batches.size());
            plan.batches.push_back({p.volumeKey, {}, 0, p.referenced});
            bytes.push_back(0);
        }
        // References are placed first, so every batch holding one comes before any
        // batch without: a render's reference is rendered in its batch or before.
        PlannedBatch& batch = plan.batches[size_t(chosen)];
        batch.hasReference |= p.referenced;
        batch.renders.push_back(i);
        batch.cost += p.cost;
        bytes[size_t(chosen)] += need;
        p.batch = chosen;
    }
}

}  // namespace ibatm
