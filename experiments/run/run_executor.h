/// @file run_executor.h
/// @brief Carries out a run's plan: renders its batches and, at the same time, writes
///        each finished render's files, metrics and record.
///
/// A render worker (one per --jobs) renders a batch in one call (core/batch_render.h)
/// and hands its images to a bounded queue; writer threads take them from there: the
/// EXR and the PNG, config.resolved.yaml, the metrics against the reference (kept in
/// memory, core of run_images.h), and last the record, the commit marker. So files and
/// metrics of batch N are written while batch N + 1 renders, and a run killed at any
/// moment leaves complete renders (with records) and temporaries only.
/// Copies of identical configs and metrics of records from earlier runs follow.
#pragma once

#include "experiments/run/run_images.h"
#include "experiments/run/run_plan.h"
#include "experiments/run/volume_cache.h"

#include <ostream>
#include <string>
#include <vector>

namespace ibatm {

struct RunExecution {
    std::vector<Record> records;      ///< per render: valid when its files are complete
    std::vector<std::string> status;  ///< "rendered", "copied", "up to date", "failed", "not selected"
    std::vector<std::string> failures;  ///< "name: message"
    std::vector<VolumeCache::Load> loads;
    int jobs = 1, threadsPerRender = 1, writers = 1;
    double renderMs = 0;   ///< the batches' render calls, summed
    double writeMs = 0;    ///< the writers' image, config and record writing, summed
    double metricsMs = 0;  ///< the metrics, summed
    double wallMs = 0;     ///< rendering and writing, start to end
};

/// Renders and writes every render the plan marks Render, copies the Copy ones, and
/// brings every record's metrics up to date. Failures of single renders are recorded
/// in the result, never thrown. With montagePanels the writers also scale each render's
/// montage panel (RenderImages::thumbnail).
RunExecution executeRun(const RunPlan& plan, const RunOptions& options, RenderImages& images, std::ostream& out,
                        bool montagePanels = false);

}  // namespace ibatm
