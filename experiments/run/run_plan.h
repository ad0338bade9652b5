/// @file run_plan.h
/// @brief What `ibatm run` will do, decided before anything renders: every render of
///        the experiment with its config hash, which are up to date, which are copies
///        of an identical config, and which share a volume and a walk of the rays.
///
/// The plan is plain data so that other front ends can filter it (e.g. a shard of a
/// cluster job keeps some batches): planRun() reads and checks every config,
/// checkUpToDate() compares with the records on disk, groupBatches() forms the walks.
#pragma once

#include "core/render_settings.h"
#include "experiments/experiment.h"
#include "experiments/experiment_runner.h"
#include "experiments/run/run_record.h"
#include "core/measure_registry.h"

#include <yaml-cpp/yaml.h>

#include <cstddef>
#include <map>
#include <memory>
#include <set>
#include <string>
#include <vector>

namespace ibatm {

/// One render of the experiment: a variant, its settings and what this run does with it.
struct PlannedRender {
    enum class Action {
        NotSelected,  ///< outside --only (its record, if any, stays as it is)
        UpToDate,     ///< a record with the same config hash and its images exist
        Render,       ///< rendered in batch `batch`
        Copy,         ///< the same config hash as `copyOf`: its files are copied
    };
    const VariantSpec* variant = nullptr;
    RenderSettings settings;
    YAML::Node resolved;  ///< every section but `volume`, defaults filled in
    YAML::Node volumeNode;
    std::shared_ptr<ConfigOrigin> origin;
    std::string volumeKey;  ///< the volume section as text: renders with equal keys share a volume
    std::string hash;       ///< the config hash (resolved config, volume, executable)
    std::string note;       ///< "" or why the fallback volume was used
    std::string dir;        ///< results/<experiment>/<variant>
    std::map<std::string, std::string> params;  ///< dotted key → value text, as set
    double cost = 0;        ///< estimated: pixels / sampling step (∝ nominal samples on one volume)
    bool selected = true;
    bool referenced = false;  ///< another render's metrics compare against it
    Action action = Action::Render;
    size_t copyOf = 0;  ///< Copy: the render whose files it takes
    int batch = -1;     ///< Render: index into RunPlan::batches
    Record record;      ///< UpToDate: the record found on disk

    const std::string& name() const { return variant->name; }
};

/// Renders of one volume that share one walk of the rays (core/batch_render.h).
struct PlannedBatch {
    std::string volumeKey;
    std::vector<size_t> renders;  ///< indices into RunPlan::renders, references first
    double cost = 0;              ///< the members' costs summed (an upper bound for one walk)
    bool hasReference = false;    ///< holds a render others' metrics compare against
};

struct RunPlan {
    ExperimentSpec spec;
    DataRoot dataRoot;
    std::string repo;    ///< the repository holding the experiment ("" when none)
    std::string outDir;  ///< results/<experiment>
    MeasureRegistry registry;  ///< keeps plugin measures loaded while the settings live
    std::vector<PlannedRender> renders;  ///< in experiment order (references first)
    std::map<std::string, size_t> byName;
    std::vector<PlannedBatch> batches;   ///< in render order: batches with references first
    std::set<std::string> notes;         ///< fallback volumes used

    RunPlan() = default;
    RunPlan(RunPlan&&) = default;
    RunPlan& operator=(RunPlan&&) = default;
    RunPlan(const RunPlan&) = delete;  // renders point into spec
    RunPlan& operator=(const RunPlan&) = delete;

    size_t count(PlannedRender::Action a) const;
};

/// Reads the experiment and every render's config, checked before anything renders
/// (@throw ConfigError naming file:line:key), and applies --only. Reads no results.
RunPlan planRun(const RunOptions& options);

/// Marks up to date the selected renders whose record has their hash and whose images
/// exist (none with `force`), and the renders of a hash done elsewhere as copies.
void checkUpToDate(RunPlan& plan, bool force);

/// Groups the renders marked Render into batches: one volume, settings that share a
/// walk (sharesWalk), at most `maxBatchBytes` of images per batch. Batches holding a
/// referenced render come first (and it first in its batch), so metrics never wait
/// for a later batch.
void groupBatches(RunPlan& plan, size_t maxBatchBytes = size_t(256) << 20);

}  // namespace ibatm
