#include "experiments/run/run_executor.h"

#include "core/batch_render.h"
#include "core/image_io.h"
#include "core/tonemap.h"
#include "experiments/cluster/cores.h"
#include "experiments/cluster/shard_report.h"
#include "experiments/montage.h"
#include "experiments/run/render_queue.h"
#include "experiments/run/run_metrics.h"
#include "experiments/run/run_progress.h"
#include "experiments/run/run_text.h"
#include "experiments/stats_file.h"

#include <tbb/task_arena.h>
#include <unistd.h>

#include <algorithm>
#include <atomic>
#include <filesystem>
#include <thread>

namespace ibatm {

namespace {

namespace fs = std::filesystem;
using Action = PlannedRender::Action;

/// Writers per run: most of a writer's time is the wait for fsync, and concurrent
/// fsyncs share the file system's journal commits.
constexpr int kWriters = 4;
/// Images waiting for a writer, at most (one batch more is always allowed).
constexpr size_t kQueueBytes = size_t(512) << 20;

void copyFileAtomic(const fs::path& from, const fs::path& to)
{
    const fs::path tmp = to.parent_path() / ("." + to.filename().string() + ".tmp." + std::to_string(::getpid()));
    std::error_code ec;
    fs::copy_file(from, tmp, fs::copy_options::overwrite_existing, ec);
    if (!ec) fs::rename(tmp, to, ec);
    if (ec) {
        fs::remove(tmp, ec);
        throw IoError(to.string(), "cannot copy from " + from.string());
    }
}

class Executor {
public:
    Executor(const RunPlan& plan, const RunOptions& options, RenderImages& images, std::ostream& out,
             bool montagePanels)
        : mMontagePanels(montagePanels), mPlan(plan), mSpec(plan.spec), mImages(images), mMetricsKey(metricsKey(plan.spec)),
          mProgress(out, int(plan.count(Action::Render) + plan.count(Action::Copy)), options.progressBar),
          mQueue(kQueueBytes),
          mOrigin{hostName(), options.shard ? options.shard->text() : ""}, mSharded(options.shard.has_value())
    {
        const size_t n = plan.renders.size();
        mRun.records.resize(n);
        mRun.status.assign(n, "not selected");
        for (size_t i = 0; i < n; ++i) {
            const PlannedRender& p = plan.renders[i];
            if (p.action == Action::UpToDate) {
                mRun.records[i] = p.record;
                mRun.status[i] = "up to date";
            }
            if (p.action == Action::Render && p.batch >= 0) {
                mCache.expect(p.volumeKey, requiredInputs(p.settings) & kNeedGradient);
                mImages.expect(i);
            }
        }
        const int hw = coresAvailable();  // what the scheduler granted, not the machine
        mRun.jobs = std::clamp(options.jobs, 1, std::max<int>(1, int(plan.batches.size())));
        mRun.threadsPerRender = std::max(1, hw / mRun.jobs);
        mRun.writers = kWriters;
        for (const auto& b : plan.batches) mReferenceBatches += b.hasReference ? 1 : 0;
    }

    RunExecution run()
    {
        const auto start = RunClock::now();
        {
            std::vector<std::thread> writers, renderers;
            for (int w = 0; w < mRun.writers; ++w) writers.emplace_back([this] { writeLoop(); });
            for (int j = 1; j < mRun.jobs; ++j) renderers.emplace_back([this] { renderLoop(); });
            renderLoop();
            for (auto& t : renderers) t.join();
            mQueue.close();
            for (auto& t : writers) t.join();
        }
        copyIdentical();
        mProgress.finish();
        mRun.wallMs = msSince(start);
        updateMetrics();
        mRun.loads = mCache.loads();
        return std::move(mRun);
    }

private:
    // --- rendering -------------------------------------------------------------------

    void renderLoop()
    {
        for (size_t b = mNextBatch++; b < mPlan.batches.size(); b = mNextBatch++) renderBatchAt(b);
    }

    void renderBatchAt(size_t b)
    {
        const PlannedBatch& batch = mPlan.batches[b];
        std::vector<RenderedItem> items(batch.renders.size());
        for (size_t k = 0; k < items.size(); ++k) {
            items[k].render = batch.renders[k];
            items[k].batch = int(b) + 1;
            items[k].batchSize = int(items.size());
        }
        try {
            const auto slot = mCache.acquire(mPlan.renders[batch.renders.front()], mSpec.baseDir);
            std::vector<RenderSettings> settings;
            for (size_t i : batch.renders) {
                const PlannedRender& p = mPlan.renders[i];
                RenderSettings s = p.settings;
                s.threads = mRun.threadsPerRender;
                slot->bound.bind(slot->volume, s, [&](const std::string& name) {
                    const YAML::Node& resolved = p.resolved;  // const: a lookup adds no key
                    const YAML::Node params = resolved["compositing"]["measures"][name];
                    return params ? emitYaml(params) : std::string();
                });
                settings.push_back(std::move(s));
            }
            const auto t = RunClock::now();
            std::vector<RenderResult> results;
            try {
                results = renderBatch(slot->volume, settings);
            } catch (const std::exception&) {
                if (settings.size() == 1) throw;
                // One bad member must not fail the others: each alone.
                for (size_t k = 0; k < settings.size(); ++k) {
                    try {
                        items[k].result = renderBatch(slot->volume, {settings[k]}).front();
                    } catch (const std::exception& e) {
                        items[k].error = e.what();
                    }
                }
            }
            const double ms = msSince(t);
            for (size_t k = 0; k < items.size(); ++k) {
                if (!results.empty()) items[k].result = std::move(results[k]);
                items[k].batchMs = ms;
                items[k].volumeYaml = slot->volumeYaml;
                items[k].datasetSource = slot->volume.stats().source;
                items[k].datasetChecksum = slot->volume.stats().checksum;
            }
            std::lock_guard lock(mMutex);
            mRun.renderMs += ms;
        } catch (const std::exception& e) {
            for (auto& item : items) item.error = e.what();
        }
        for (size_t i : batch.renders) mCache.release(mPlan.renders[i].volumeKey);
        // Every batch holding a reference is queued before any other, so a writer that
        // waits for a reference waits for an image already being written.
        {
            std::unique_lock lock(mMutex);
            mReferenceQueued.wait(lock, [&] { return batch.hasReference || mReferenceBatchesQueued == mReferenceBatches; });
        }
        for (auto& item : items) mQueue.push(std::move(item));
        if (batch.hasReference) {
            std::lock_guard lock(mMutex);
            ++mReferenceBatchesQueued;
            mReferenceQueued.notify_all();
        }
    }

    // --- writing ---------------------------------------------------------------------

    void writeLoop()
    {
        // Each writer computes its metrics alone: parallelism comes from the writers,
        // and the render's arena keeps its cores.
        tbb::task_arena serial(1);
        while (auto item = mQueue.pop()) serial.execute([&] { write(*item); });
    }

    void write(RenderedItem& item)
    {
        const size_t i = item.render;
        const PlannedRender& p = mPlan.renders[i];
        if (!item.error.empty()) {
            fail(i, item.error);
            mProgress.done(p.name(), "failed");
            return;
        }
        try {
            const auto t = RunClock::now();
            const Image& hdr = item.result.image;
            for (const float v : hdr.pixels)
                if (!std::isfinite(v)) throw ValueError("the render produced a non-finite value");
            fs::create_directories(p.dir);
            const auto& tm = p.settings.tonemap;
            const Image display = toneMap(hdr, tm.brightness, tm.contrast, tm.gamma);
            writeImageAtomic(hdr, (fs::path(p.dir) / "out.exr").string());
            writeImageAtomic(display, (fs::path(p.dir) / "out.png").string());
            writeTextAtomic((fs::path(p.dir) / "config.resolved.yaml").string(),
                            "# " + p.name() + " of " + mSpec.name + ", config hash " + p.hash + "\n" + item.volumeYaml +
                                "\n" + emitYaml(p.resolved) + "\n");
            const Image shown = pngQuantized(display);
            Record r;
            r.valid = true;
            r.hash = p.hash;
            r.role = p.variant->isReference ? "reference" : "variant";
            r.note = p.note;
            const RenderStats& st = item.result.stats;
            r.renderMs = st.renderMs;
            r.samples = st.samplesEvaluated;
            r.samplesNominal = st.samplesNominal;
            r.rays = st.rays;
            r.threads = st.threads;
            r.width = st.width;
            r.height = st.height;
            r.batch = item.batch;
            r.batchSize = item.batchSize;
            r.batchMs = item.batchMs;
            r.datasetSource = item.datasetSource;
            r.datasetChecksum = item.datasetChecksum;
            r.origin = mOrigin;
            const double writeMs = msSince(t);
            const auto m = RunClock::now();
            metricsNow(i, r, shown, hdr);
            const double metricsMs = msSince(m);
            const auto w = RunClock::now();
            Image thumbnail = montagePanel(p, shown);
            writeRecord(p.dir, p.name(), r);  // last: the commit marker
            mImages.put(i, shown, hdr, std::move(thumbnail));
            std::lock_guard lock(mMutex);
            mRun.records[i] = r;
            mRun.status[i] = "rendered";
            mRun.writeMs += writeMs + msSince(w);
            mRun.metricsMs += metricsMs;
        } catch (const std::exception& e) {
            fail(i, e.what());
            mProgress.done(p.name(), "failed");
            return;
        }
        mProgress.done(p.name(), formatNumber("%.0f ms", item.result.stats.renderMs));
    }

    /// The montage's panel of a render, scaled here while the next batch renders; empty
    /// when the montage does not show it or the scaling failed (the montage tries again
    /// and reports why).
    Image montagePanel(const PlannedRender& p, const Image& shown) const
    {
        if (!mMontagePanels || p.variant->isReference) return Image();
        try {
            return montagePanelImage(shown, mSpec.montage.panelWidth);
        } catch (const std::exception&) {
            return Image();
        }
    }

    /// The metrics of a render just made, when its reference is rendered in this run or
    /// up to date (a copied reference exists only later: updateMetrics() does those).
    void metricsNow(size_t i, Record& r, const Image& display, const Image& hdr)
    {
        const PlannedRender& p = mPlan.renders[i];
        if (p.variant->isReference) return;
        const std::string& refName = p.variant->reference;
        std::shared_ptr<const RenderImagePair> ref;
        if (!refName.empty()) {
            const size_t k = mPlan.byName.at(refName);
            const Action a = mPlan.renders[k].action;
            const bool available = (a == Action::Render && mPlan.renders[k].batch >= 0) || a == Action::UpToDate;
            if (!available) return;
            ref = mImages.get(k);  // waits for a reference still being written
            if (!ref) return;      // it failed: no metrics, as without a reference image
        }
        r.metrics = computeMetrics(mSpec, display, hdr, ref.get());
        r.metricsKey = mMetricsKey;
        r.reference = refName;
        r.referenceHash = ref ? mPlan.renders[mPlan.byName.at(refName)].hash : "";
    }

    void fail(size_t i, const std::string& what)
    {
        mImages.fail(i);
        std::lock_guard lock(mMutex);
        mRun.status[i] = "failed";
        mRun.failures.push_back(mPlan.renders[i].name() + ": " + what);
        mProgress.message("FAILED " + mPlan.renders[i].name() + ": " + what);
    }

    // --- after the renders -----------------------------------------------------------

    void copyIdentical()
    {
        for (size_t i = 0; i < mPlan.renders.size(); ++i) {
            const PlannedRender& p = mPlan.renders[i];
            if (p.action != Action::Copy) continue;
            const size_t src = p.copyOf;
            const PlannedRender& from = mPlan.renders[src];
            try {
                if (!mRun.records[src].valid) throw ValueError("its identical render " + from.name() + " failed");
                fs::create_directories(p.dir);
                for (const char* f : {"out.exr", "out.png", "config.resolved.yaml"})
                    copyFileAtomic(fs::path(from.dir) / f, fs::path(p.dir) / f);
                Record r = mRun.records[src];
                r.role = p.variant->isReference ? "reference" : "variant";
                r.copiedFrom = from.name();
                r.metrics.clear();  // its own, against its own reference: updateMetrics()
                r.reference.clear();
                r.referenceHash.clear();
                r.metricsKey.clear();
                writeRecord(p.dir, p.name(), r);
                mRun.records[i] = r;
                mRun.status[i] = "copied";
                mProgress.done(p.name(), "same config as " + from.name() + ", copied");
            } catch (const std::exception& e) {
                fail(i, e.what());
            }
        }
    }

    /// Metrics of every valid record computed against something else (another key,
    /// reference or reference hash): copies, and records of earlier runs.
    void updateMetrics()
    {
        for (size_t i = 0; i < mPlan.renders.size(); ++i) {
            Record& r = mRun.records[i];
            const PlannedRender& p = mPlan.renders[i];
            if (!r.valid || p.variant->isReference) continue;
            if (mSharded && !p.selected) continue;  // another shard's record: the plain run updates it
            const std::string& refName = p.variant->reference;
            const size_t k = refName.empty() ? 0 : mPlan.byName.at(refName);
            const Record* ref = refName.empty() ? nullptr : &mRun.records[k];
            if (ref && !ref->valid) continue;  // the reference failed or was not rendered
            const std::string refHash = ref ? ref->hash : "";
            if (r.metricsKey == mMetricsKey && r.reference == refName && r.referenceHash == refHash) continue;
            try {
                const auto t = RunClock::now();
                const auto own = mImages.get(i);
                const auto refImages = ref ? mImages.get(k) : nullptr;
                if (!own || (ref && !refImages)) continue;
                r.metrics = computeMetrics(mSpec, own->display, own->hdr, refImages.get());
                r.metricsKey = mMetricsKey;
                r.reference = refName;
                r.referenceHash = refHash;
                writeRecord(p.dir, p.name(), r);
                mRun.metricsMs += msSince(t);
            } catch (const std::exception& e) {
                fail(i, std::string("metrics: ") + e.what());
            }
        }
    }

    const bool mMontagePanels;
    const RunPlan& mPlan;
    const ExperimentSpec& mSpec;
    RenderImages& mImages;
    const std::string mMetricsKey;
    Progress mProgress;
    RenderQueue mQueue;
    VolumeCache mCache;
    RunExecution mRun;
    const RecordOrigin mOrigin;  ///< written into every record rendered here
    const bool mSharded;
    std::atomic<size_t> mNextBatch{0};
    std::mutex mMutex;
    std::condition_variable mReferenceQueued;
    int mReferenceBatches = 0, mReferenceBatchesQueued = 0;
};

}  // namespace

RunExecution executeRun(const RunPlan& plan, const RunOptions& options, RenderImages& images, std::ostream& out,
                        bool montagePanels)
{
    return Executor(plan, options, images, out, montagePanels).run();
}

}  // namespace ibatm
