#include "experiments/experiment_runner.h"

#include "core/image_io.h"
#include "core/image_metrics.h"
#include "core/render_config.h"
#include "core/renderer.h"
#include "core/tonemap.h"
#include "experiments/bound_measures.h"
#include "experiments/claims/boundary_contrast.h"
#include "experiments/experiment.h"
#include "experiments/json_writer.h"
#include "experiments/montage.h"
#include "experiments/provenance.h"
#include "experiments/stats_file.h"
#include "measures/register_builtin.h"

#include <fcntl.h>
#include <fnmatch.h>
#include <spawn.h>
#include <sys/file.h>
#include <sys/wait.h>
#include <unistd.h>

#include <atomic>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <iostream>
#include <map>
#include <mutex>
#include <set>
#include <sstream>
#include <thread>

extern char** environ;

namespace ibatm {

namespace {

namespace fs = std::filesystem;
using Clock = std::chrono::steady_clock;

double msSince(Clock::time_point t) { return std::chrono::duration<double, std::milli>(Clock::now() - t).count(); }

std::string emitYaml(const YAML::Node& n)
{
    YAML::Emitter e;
    e << n;
    return e.c_str();
}

std::string formatNumber(const char* fmt, double v)
{
    char buf[64];
    std::snprintf(buf, sizeof buf, fmt, v);
    return buf;
}

std::string formatDuration(double seconds)
{
    const int s = int(std::lround(seconds));
    if (s < 60) return std::to_string(s) + "s";
    if (s < 3600) return std::to_string(s / 60) + "m" + formatNumber("%02.0f", double(s % 60)) + "s";
    return std::to_string(s / 3600) + "h" + formatNumber("%02.0f", double(s / 60 % 60)) + "m";
}

/// One render of the experiment, parsed and hashed before anything is rendered.
struct Prepared {
    const VariantSpec* spec = nullptr;
    RenderSettings settings;
    YAML::Node resolved;  ///< every section but `volume`, defaults filled in
    YAML::Node volumeNode;
    std::shared_ptr<ConfigOrigin> origin;
    std::string volumeKey;  ///< the volume section as text: the cache key
    std::string hash;
    std::string note;
    std::string dir;
    std::map<std::string, std::string> params;  ///< dotted key → value text, as set
};

/// What `metrics.json` holds: the commit marker of a finished render.
struct Record {
    bool valid = false;
    std::string hash, role, note, copiedFrom, datasetSource, datasetChecksum;
    double renderMs = NAN;
    int64_t samples = 0, samplesNominal = 0, rays = 0;
    int threads = 0, width = 0, height = 0;
    std::string reference, referenceHash, metricsKey;  ///< what the metrics were computed against
    std::map<std::string, double> metrics;
};

double numberOr(const YAML::Node& n, const std::string& key, double def)
{
    const YAML::Node v = n[key];
    if (!v.IsDefined() || v.IsNull()) return def;
    try {
        return v.as<double>();
    } catch (const YAML::Exception&) {
        return def;
    }
}

std::string stringOr(const YAML::Node& n, const std::string& key)
{
    const YAML::Node v = n[key];
    return v.IsDefined() && v.IsScalar() ? v.Scalar() : std::string();
}

/// Reads a record; a missing or unreadable one is simply not valid (the render reruns).
Record readRecord(const std::string& dir)
{
    Record r;
    const fs::path file = fs::path(dir) / "metrics.json";
    std::error_code ec;
    if (!fs::exists(file, ec)) return r;
    try {
        const YAML::Node n = YAML::LoadFile(file.string());  // JSON is YAML
        r.hash = stringOr(n, "config_hash");
        r.role = stringOr(n, "role");
        r.note = stringOr(n, "note");
        r.copiedFrom = stringOr(n, "copied_from");
        r.datasetSource = stringOr(n, "dataset");
        r.datasetChecksum = stringOr(n, "dataset_checksum");
        r.renderMs = numberOr(n, "render_ms", NAN);
        r.samples = int64_t(numberOr(n, "samples", 0));
        r.samplesNominal = int64_t(numberOr(n, "samples_nominal", 0));
        r.rays = int64_t(numberOr(n, "rays", 0));
        r.threads = int(numberOr(n, "threads", 0));
        r.width = int(numberOr(n, "width", 0));
        r.height = int(numberOr(n, "height", 0));
        r.reference = stringOr(n, "reference");
        r.referenceHash = stringOr(n, "reference_hash");
        r.metricsKey = stringOr(n, "metrics_key");
        if (const YAML::Node m = n["metrics"]; m.IsMap())
            for (const auto& kv : m) {
                const std::string v = kv.second.IsScalar() ? kv.second.Scalar() : "";
                r.metrics[kv.first.Scalar()] = kv.second.IsNull() ? NAN
                                               : v == "inf"       ? INFINITY
                                               : v == "-inf"      ? -INFINITY
                                                                  : kv.second.as<double>();
            }
        r.valid = !r.hash.empty();
    } catch (const YAML::Exception&) {
        r.valid = false;
    }
    return r;
}

void writeRecord(const std::string& dir, const std::string& name, const Record& r)
{
    JsonWriter j;
    j.beginObject();
    j.field("name", name).field("role", r.role).field("config_hash", r.hash);
    j.field("render_ms", r.renderMs).field("samples", r.samples).field("samples_nominal", r.samplesNominal);
    j.field("rays", r.rays).field("threads", r.threads).field("width", r.width).field("height", r.height);
    j.field("dataset", r.datasetSource).field("dataset_checksum", r.datasetChecksum);
    j.field("note", r.note).field("copied_from", r.copiedFrom);
    j.field("reference", r.reference).field("reference_hash", r.referenceHash).field("metrics_key", r.metricsKey);
    j.key("metrics").beginObject();
    for (const auto& [k, v] : r.metrics) {
        // +inf (PSNR of identical images) is kept as a string; JSON has no infinity.
        if (std::isinf(v)) j.field(k, std::string(v > 0 ? "inf" : "-inf"));
        else j.field(k, v);
    }
    j.endObject();
    j.endObject();
    writeTextAtomic((fs::path(dir) / "metrics.json").string(), j.str() + "\n");
}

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

/// Loaded volumes, shared by the variants with the same volume section.
class VolumeCache {
public:
    struct Slot {
        std::mutex mutex;
        bool loaded = false;
        bool needGradients = false;
        int users = 0;
        Volume volume;
        std::string volumeYaml;  ///< "volume:\n  ..." resolved, for config.resolved.yaml
        double loadMs = 0, gradientMs = 0;
        BoundMeasures bound;     ///< the variants' measures bound to this volume, each once
    };

    /// Announces one future user (before any acquire), so the slot knows when it is done.
    void expect(const std::string& key, bool needGradients)
    {
        std::lock_guard lock(mMutex);
        auto& s = mSlots[key];
        if (!s) s = std::make_shared<Slot>();
        ++s->users;
        s->needGradients |= needGradients;
    }

    std::shared_ptr<Slot> acquire(const Prepared& p, const std::string& baseDir)
    {
        std::shared_ptr<Slot> s;
        {
            std::lock_guard lock(mMutex);
            s = mSlots.at(p.volumeKey);
        }
        std::lock_guard lock(s->mutex);
        if (!s->loaded) {
            const auto start = Clock::now();
            ParamDict vd(p.volumeNode, p.origin, "volume");
            Volume v = loadVolume(vd, baseDir);
            vd.checkUnused();
            s->loadMs = msSince(start);
            // Gradients once for every variant that reads g, before any of them renders:
            // render() would otherwise compute them while another thread samples.
            if (s->needGradients) {
                const auto g = Clock::now();
                v.computeGradients();
                s->gradientMs = msSince(g);
            }
            YAML::Node doc(YAML::NodeType::Map);
            doc["volume"] = vd.resolved();
            s->volumeYaml = emitYaml(doc);
            s->volume = std::move(v);
            s->loaded = true;
            std::lock_guard mapLock(mMutex);
            mLoads.push_back({s->volume.stats(), s->volume.geometry(), s->loadMs, s->gradientMs});
        }
        return s;
    }

    /// One user is done; the last one frees the volume.
    void release(const std::string& key)
    {
        std::lock_guard lock(mMutex);
        auto it = mSlots.find(key);
        if (it != mSlots.end() && --it->second->users == 0) mSlots.erase(it);
    }

    struct Load {
        VolumeStats stats;
        VolumeGeometry geometry;
        double loadMs, gradientMs;
    };
    std::vector<Load> loads() const
    {
        std::lock_guard lock(mMutex);
        return mLoads;
    }

private:
    mutable std::mutex mMutex;
    std::map<std::string, std::shared_ptr<Slot>> mSlots;
    std::vector<Load> mLoads;
};

/// A progress bar with ETA on a terminal, one plain line per render otherwise.
class Progress {
public:
    Progress(std::ostream& out, int total, bool bar) : mOut(out), mTotal(total), mBar(bar), mStart(Clock::now()) {}

    void done(const std::string& name, const std::string& what)
    {
        std::lock_guard lock(mMutex);
        ++mDone;
        const double elapsed = msSince(mStart) / 1e3;
        const double eta = mDone > 0 ? elapsed / mDone * (mTotal - mDone) : 0;
        const std::string count = "[" + std::to_string(mDone) + "/" + std::to_string(mTotal) + "]";
        if (mBar) {
            constexpr int kWidth = 28;
            const int filled = mTotal > 0 ? kWidth * mDone / mTotal : kWidth;
            mOut << "\r\033[K[" << std::string(size_t(filled), '#') << std::string(size_t(kWidth - filled), '.')
                 << "] " << mDone << "/" << mTotal << "  " << name << "  " << what << "  ETA "
                 << formatDuration(eta) << std::flush;
        } else {
            mOut << count << " " << name << ": " << what << " (elapsed " << formatDuration(elapsed) << ", ETA "
                 << formatDuration(eta) << ")\n"
                 << std::flush;
        }
    }
    /// A line that must not be overwritten by the bar.
    void message(const std::string& line)
    {
        std::lock_guard lock(mMutex);
        mOut << (mBar ? "\r\033[K" : "") << line << "\n" << std::flush;
    }
    void finish()
    {
        if (mBar && mTotal > 0) mOut << "\n";
    }

private:
    std::ostream& mOut;
    int mTotal, mDone = 0;
    bool mBar;
    Clock::time_point mStart;
    std::mutex mMutex;
};

// --- metrics -------------------------------------------------------------------------

std::string metricsKey(const ExperimentSpec& spec)
{
    std::string k = spec.compareHdr ? "hdr:" : "display:";
    for (const auto& m : spec.metrics) k += m + ",";
    return k;
}

constexpr double kCoveredLevel = 0.05;

std::map<std::string, double> computeMetrics(const ExperimentSpec& spec, const Image& display, const Image& hdr,
                                             const Image* refDisplay, const Image* refHdr)
{
    std::map<std::string, double> out;
    bool needRef = false;
    for (const auto& m : spec.metrics) needRef |= metricNeedsReference(m);
    if (needRef && refDisplay) {
        const ImageMetrics im = spec.compareHdr ? computeImageMetrics(*refHdr, hdr) : computeImageMetrics(*refDisplay, display);
        const std::map<std::string, double> all = {{"mse", im.mse},   {"rmse", im.rmse}, {"max_abs_error", im.maxAbsError},
                                                   {"psnr", im.psnr}, {"ssim", im.ssim}, {"ms_ssim", im.msSsim.value_or(NAN)},
                                                   {"flip", im.flip}};
        for (const auto& m : spec.metrics)
            if (m == "boundary_contrast")
                out[m] = boundaryContrast(display, *refDisplay).contrast;
            else if (metricNeedsReference(m))
                out[m] = all.at(m);
    }
    // Image statistics of the display image: what a viewer sees. A pixel counts as
    // covered when its mean display value reaches kCoveredLevel (13/255): every ray
    // through non-zero data gives some colour, so "not black" would not change with
    // the weights; "clearly visible" does.
    double sum = 0;
    int64_t covered = 0;
    const Image rgb = toRgb(display);
    for (int y = 0; y < rgb.height; ++y) {
        double row = 0;
        for (int x = 0; x < rgb.width; ++x) {
            const float r = rgb.at(x, y, 0), g = rgb.at(x, y, 1), b = rgb.at(x, y, 2);
            row += double(r) + g + b;
            if ((double(r) + g + b) / 3 >= kCoveredLevel) ++covered;
        }
        sum += row;
    }
    const double pixels = double(rgb.width) * rgb.height;
    for (const auto& m : spec.metrics) {
        if (m == "mean_brightness") out[m] = pixels > 0 ? sum / (3 * pixels) : NAN;
        if (m == "coverage") out[m] = pixels > 0 ? double(covered) / pixels : NAN;
    }
    return out;
}

// --- metrics.csv ---------------------------------------------------------------------

std::string csvField(const std::string& s)
{
    if (s.find_first_of(",\"\n") == std::string::npos) return s;
    std::string q = "\"";
    for (char c : s) q += c == '"' ? std::string("\"\"") : std::string(1, c);
    return q + "\"";
}

std::string csvNumber(double v, const char* fmt = "%.9g")
{
    if (std::isnan(v)) return "";
    if (std::isinf(v)) return v > 0 ? "inf" : "-inf";
    return formatNumber(fmt, v);
}

std::vector<std::string> csvHeader(const ExperimentSpec& spec)
{
    std::vector<std::string> h = {"name", "role", "group", "block"};
    h.insert(h.end(), spec.paramKeys.begin(), spec.paramKeys.end());
    for (const char* k : {"config_hash", "render_ms", "samples", "samples_nominal", "width", "height", "reference"})
        h.push_back(k);
    h.insert(h.end(), spec.metrics.begin(), spec.metrics.end());
    h.push_back("note");
    return h;
}

std::vector<std::string> csvRow(const ExperimentSpec& spec, const Prepared& p, const Record& r)
{
    const VariantSpec& v = *p.spec;
    std::vector<std::string> row = {v.name, v.isReference ? "reference" : "variant", v.group, v.block};
    for (const auto& k : spec.paramKeys) row.push_back(p.params.count(k) ? p.params.at(k) : "");
    row.insert(row.end(), {r.hash, csvNumber(r.renderMs, "%.3f"), std::to_string(r.samples),
                           std::to_string(r.samplesNominal), std::to_string(r.width), std::to_string(r.height),
                           v.reference});
    for (const auto& m : spec.metrics) row.push_back(r.metrics.count(m) ? csvNumber(r.metrics.at(m)) : "");
    row.push_back(r.note);
    return row;
}

std::string joinCsv(const std::vector<std::string>& fields)
{
    std::string line;
    for (size_t i = 0; i < fields.size(); ++i) line += (i ? "," : "") + csvField(fields[i]);
    return line + "\n";
}

// --- index.html ----------------------------------------------------------------------

std::string html(const std::string& s)
{
    std::string o;
    for (char c : s) {
        switch (c) {
        case '<': o += "&lt;"; break;
        case '>': o += "&gt;"; break;
        case '&': o += "&amp;"; break;
        case '"': o += "&quot;"; break;
        default: o += c;
        }
    }
    return o;
}

// --- the plot script -----------------------------------------------------------------

/// Runs /usr/bin/python3 (Debian's, with matplotlib; IBATM_PYTHON overrides) on
/// experiments/plot_experiment.py. Returns "" or what went wrong.
std::string runPlot(const std::string& csv, const PlotSpec& plot, const std::string& outPng)
{
    const char* env = std::getenv("IBATM_PYTHON");
    const std::string python = env && *env ? env : "/usr/bin/python3";
    const std::string script = (fs::path(sourceDir()) / "experiments" / "plot_experiment.py").string();
    std::error_code ec;
    if (!fs::exists(script, ec)) return "plot script " + script + " not found";
    std::vector<std::string> args = {python, script, "--csv", csv, "--spec", plot.json, "--out", outPng};
    std::vector<char*> argv;
    for (auto& a : args) argv.push_back(a.data());
    argv.push_back(nullptr);
    pid_t pid = 0;
    if (::posix_spawn(&pid, python.c_str(), nullptr, nullptr, argv.data(), environ) != 0)
        return "cannot start " + python;
    int status = 0;
    ::waitpid(pid, &status, 0);
    if (!WIFEXITED(status) || WEXITSTATUS(status) != 0)
        return python + " " + script + " failed (exit " + std::to_string(WIFEXITED(status) ? WEXITSTATUS(status) : -1) +
               ")";
    return "";
}

/// Holds an exclusive lock on results/<experiment>/.lock for the run's lifetime.
class RunLock {
public:
    explicit RunLock(const std::string& dir)
    {
        const std::string path = (fs::path(dir) / ".lock").string();
        mFd = ::open(path.c_str(), O_CREAT | O_RDWR | O_CLOEXEC, 0644);
        if (mFd < 0) throw IoError(path, "cannot create the lock file");
        if (::flock(mFd, LOCK_EX | LOCK_NB) != 0) {
            ::close(mFd);
            throw IoError(dir, "another `ibatm run` is writing this experiment");
        }
    }
    ~RunLock() { ::close(mFd); }
    RunLock(const RunLock&) = delete;
    RunLock& operator=(const RunLock&) = delete;

private:
    int mFd = -1;
};

/// Removes temporaries a killed run left behind (hidden `.NAME.tmp.PID` files).
void removeStaleTemporaries(const std::string& dir)
{
    std::error_code ec;
    std::vector<fs::path> stale;
    for (auto it = fs::recursive_directory_iterator(dir, ec); !ec && it != fs::recursive_directory_iterator();
         it.increment(ec)) {
        const std::string n = it->path().filename().string();
        if (it->is_regular_file() && n.size() > 1 && n[0] == '.' && n.find(".tmp.") != std::string::npos)
            stale.push_back(it->path());
    }
    for (const auto& p : stale) fs::remove(p, ec);
}

std::string paramText(const YAML::Node& v)
{
    if (v.IsScalar()) return v.Scalar();
    YAML::Emitter e;
    e.SetMapFormat(YAML::Flow);
    e.SetSeqFormat(YAML::Flow);
    e << v;
    return e.c_str();
}

}  // namespace

bool matchesPattern(const std::string& name, const std::string& pattern)
{
    return ::fnmatch(pattern.c_str(), name.c_str(), 0) == 0;
}

RunSummary runExperiment(const RunOptions& options)
{
    std::ostream& out = options.out ? *options.out : std::cout;
    const std::string started = utcNow();
    const auto t0 = Clock::now();
    RunSummary summary;

    // --- the experiment and every variant's config, checked before any render --------
    const ExperimentSpec spec = loadExperiment(options.experimentFile);
    const DataRoot dataRoot = findDataRoot(options.dataRoot, options.experimentFile);
    const std::string repo = findRepositoryRoot(fs::path(options.experimentFile).parent_path().string());
    const fs::path outRoot = !options.outRoot.empty() ? fs::path(options.outRoot)
                             : !repo.empty()          ? fs::path(repo) / "results"
                                                      : fs::path("results");
    summary.outDir = (outRoot / spec.name).string();
    out << "ibatm run: " << spec.name << " (" << spec.variants.size() << " renders) -> " << summary.outDir << "\n";
    out << "data root: " << (dataRoot.dir.empty() ? "<none>" : dataRoot.dir) << " (" << dataRoot.source
        << (dataRoot.exists ? ")" : ", missing: data: volumes fall back to the built-in volume)") << "\n";

    // Measure plugins named by any variant (`plugins:`, relative to the experiment's
    // base) join the built-ins and IBATM_PLUGIN_PATH's, as for `ibatm render`.
    std::vector<VariantConfig> configs;
    std::vector<std::string> plugins;
    for (const auto& v : spec.variants) {
        configs.push_back(buildVariantConfig(spec, v, options.overrides, dataRoot));
        ParamDict dict(configs.back().root, configs.back().origin);
        for (const auto& lib : dict.getStrings("plugins", {}))
            plugins.push_back(fs::path(lib).is_absolute() ? lib : (fs::path(spec.baseDir) / lib).string());
    }
    const MeasureRegistry registry = measureRegistryWithPlugins(plugins);
    std::vector<Prepared> prepared;
    std::map<std::string, size_t> byName;
    for (size_t i = 0; i < spec.variants.size(); ++i) {
        const auto& v = spec.variants[i];
        const VariantConfig& vc = configs[i];
        Prepared p;
        p.spec = &v;
        p.origin = vc.origin;
        p.note = vc.note;
        ParamDict dict(vc.root, vc.origin);
        p.settings = parseRenderSettings(dict, registry);
        dict.getStrings("plugins", {});  // loaded above; kept in the resolved config
        if (!dict.has("volume")) throw dict.error("volume", "is required (a path or a generator)");
        dict.markRead("volume");
        dict.checkUnused({"volume"});
        p.resolved = dict.resolved();
        p.volumeNode = vc.root["volume"];
        p.volumeKey = emitYaml(p.volumeNode) + "\nbase: " + spec.baseDir;
        p.hash = fnv1a64(emitYaml(p.resolved) + "\n" + p.volumeKey + "\nexecutable: " + executableChecksum());
        p.dir = (fs::path(summary.outDir) / v.name).string();
        for (const auto& a : v.assignments) p.params[a.key] = paramText(a.value);
        byName[v.name] = prepared.size();
        prepared.push_back(std::move(p));
    }
    std::set<std::string> notes;
    for (const auto& p : prepared)
        if (!p.note.empty() && notes.insert(p.note).second) out << "note: " << p.note << "\n";

    // --- which renders this run does ----------------------------------------------------
    std::vector<bool> selected(prepared.size(), options.only.empty());
    if (!options.only.empty()) {
        for (size_t i = 0; i < prepared.size(); ++i)
            if (matchesPattern(prepared[i].spec->name, options.only)) {
                selected[i] = true;
                if (!prepared[i].spec->reference.empty()) selected[byName.at(prepared[i].spec->reference)] = true;
            }
        if (std::find(selected.begin(), selected.end(), true) == selected.end())
            throw UsageError("--only " + options.only + " matches no variant of " + spec.name);
    }

    fs::create_directories(summary.outDir);
    const RunLock runLock(summary.outDir);
    removeStaleTemporaries(summary.outDir);

    std::vector<Record> records(prepared.size());
    std::vector<std::string> status(prepared.size(), "not selected");
    std::map<std::string, size_t> doneByHash;  // a finished render of each config hash
    for (size_t i = 0; i < prepared.size(); ++i) {
        Record r = readRecord(prepared[i].dir);
        const bool filesThere = fs::exists(fs::path(prepared[i].dir) / "out.exr") &&
                                fs::exists(fs::path(prepared[i].dir) / "out.png");
        if (r.valid && r.hash == prepared[i].hash && filesThere && !options.force) {
            records[i] = std::move(r);
            status[i] = "up to date";
            doneByHash.emplace(prepared[i].hash, i);
        }
    }
    std::vector<size_t> toRender, toCopy;
    {
        std::map<std::string, size_t> firstOfHash;
        for (size_t i = 0; i < prepared.size(); ++i) {
            if (!selected[i] || records[i].valid) continue;
            if (doneByHash.count(prepared[i].hash) || firstOfHash.count(prepared[i].hash)) {
                toCopy.push_back(i);
            } else {
                firstOfHash[prepared[i].hash] = i;
                toRender.push_back(i);
            }
        }
        for (auto& [h, i] : firstOfHash) doneByHash.emplace(h, i);
    }
    // References first (metrics need them), then grouped by volume so each loads once.
    std::stable_sort(toRender.begin(), toRender.end(), [&](size_t a, size_t b) {
        const bool ra = prepared[a].spec->isReference, rb = prepared[b].spec->isReference;
        if (ra != rb) return ra;
        return prepared[a].volumeKey < prepared[b].volumeKey;
    });
    summary.skipped = int(std::count(status.begin(), status.end(), "up to date"));
    if (summary.skipped > 0) out << summary.skipped << " renders up to date (same config hash), skipped\n";

    // --- render -----------------------------------------------------------------------
    VolumeCache cache;
    for (size_t i : toRender)
        cache.expect(prepared[i].volumeKey, requiredInputs(prepared[i].settings) & kNeedGradient);
    const int hw = int(std::max(1u, std::thread::hardware_concurrency()));
    const int jobs = std::clamp(options.jobs, 1, std::max<int>(1, int(toRender.size())));
    const int threadsPerRender = std::max(1, hw / jobs);
    Progress progress(out, int(toRender.size() + toCopy.size()), options.progressBar);
    std::mutex failMutex;
    const auto fail = [&](size_t i, const std::string& what) {
        std::lock_guard failLock(failMutex);
        status[i] = "failed";
        summary.failures.push_back(prepared[i].spec->name + ": " + what);
        progress.message("FAILED " + prepared[i].spec->name + ": " + what);
    };

    std::atomic<size_t> next{0};
    std::mutex recordMutex;
    const auto worker = [&]() {
        for (size_t k = next++; k < toRender.size(); k = next++) {
            const size_t i = toRender[k];
            Prepared& p = prepared[i];
            try {
                const auto slot = cache.acquire(p, spec.baseDir);
                RenderSettings settings = p.settings;
                settings.threads = threadsPerRender;
                slot->bound.bind(slot->volume, settings, [&](const std::string& name) {
                    const YAML::Node& resolved = p.resolved;  // const: a lookup adds no key
                    const YAML::Node params = resolved["compositing"]["measures"][name];
                    return params ? emitYaml(params) : std::string();
                });
                const RenderResult result = render(slot->volume, settings);
                for (const float v : result.image.pixels)
                    if (!std::isfinite(v)) throw ValueError("the render produced a non-finite value");
                fs::create_directories(p.dir);
                const auto& tm = settings.tonemap;
                writeImageAtomic(result.image, (fs::path(p.dir) / "out.exr").string());
                writeImageAtomic(toneMap(result.image, tm.brightness, tm.contrast, tm.gamma),
                                 (fs::path(p.dir) / "out.png").string());
                writeTextAtomic((fs::path(p.dir) / "config.resolved.yaml").string(),
                                "# " + p.spec->name + " of " + spec.name + ", config hash " + p.hash + "\n" +
                                    slot->volumeYaml + "\n" + emitYaml(p.resolved) + "\n");
                Record r;
                r.valid = true;
                r.hash = p.hash;
                r.role = p.spec->isReference ? "reference" : "variant";
                r.note = p.note;
                r.renderMs = result.stats.renderMs;
                r.samples = result.stats.samplesEvaluated;
                r.samplesNominal = result.stats.samplesNominal;
                r.rays = result.stats.rays;
                r.threads = result.stats.threads;
                r.width = result.stats.width;
                r.height = result.stats.height;
                r.datasetSource = slot->volume.stats().source;
                r.datasetChecksum = slot->volume.stats().checksum;
                writeRecord(p.dir, p.spec->name, r);  // last: the commit marker
                {
                    std::lock_guard rl(recordMutex);
                    records[i] = r;
                    status[i] = "rendered";
                }
                progress.done(p.spec->name, formatNumber("%.0f ms", r.renderMs));
            } catch (const std::exception& e) {
                fail(i, e.what());
                progress.done(p.spec->name, "failed");
            }
            cache.release(p.volumeKey);
        }
    };
    {
        std::vector<std::thread> threads;
        for (int j = 1; j < jobs; ++j) threads.emplace_back(worker);
        worker();
        for (auto& t : threads) t.join();
    }
    for (size_t i : toCopy) {
        const size_t src = doneByHash.at(prepared[i].hash);
        try {
            if (!records[src].valid) throw ValueError("its identical render " + prepared[src].spec->name + " failed");
            fs::create_directories(prepared[i].dir);
            for (const char* f : {"out.exr", "out.png", "config.resolved.yaml"})
                copyFileAtomic(fs::path(prepared[src].dir) / f, fs::path(prepared[i].dir) / f);
            Record r = records[src];
            r.role = prepared[i].spec->isReference ? "reference" : "variant";
            r.copiedFrom = prepared[src].spec->name;
            r.metrics.clear();  // its own, against its own reference, below
            r.reference.clear();
            r.referenceHash.clear();
            r.metricsKey.clear();
            writeRecord(prepared[i].dir, prepared[i].spec->name, r);
            records[i] = r;
            status[i] = "copied";
            progress.done(prepared[i].spec->name, "same config as " + prepared[src].spec->name + ", copied");
        } catch (const std::exception& e) {
            fail(i, e.what());
        }
    }
    progress.finish();
    summary.rendered = int(std::count(status.begin(), status.end(), "rendered"));
    summary.copied = int(std::count(status.begin(), status.end(), "copied"));

    // --- metrics against the references (only where the record is out of date) ---------
    const std::string mkey = metricsKey(spec);
    std::map<std::string, std::pair<Image, Image>> refImages;  // name → display, hdr
    const auto images = [&](size_t i) {
        const fs::path d(prepared[i].dir);
        return std::pair<Image, Image>{readImage((d / "out.png").string()),
                                       spec.compareHdr ? readImage((d / "out.exr").string()) : Image()};
    };
    for (size_t i = 0; i < prepared.size(); ++i) {
        Record& r = records[i];
        if (!r.valid || prepared[i].spec->isReference) continue;
        const std::string& refName = prepared[i].spec->reference;
        const Record* ref = refName.empty() ? nullptr : &records[byName.at(refName)];
        if (ref && !ref->valid) continue;  // the reference failed or was not rendered
        const std::string refHash = ref ? ref->hash : "";
        if (r.metricsKey == mkey && r.reference == refName && r.referenceHash == refHash) continue;
        try {
            const auto [display, hdr] = images(i);
            const std::pair<Image, Image>* refImg = nullptr;
            if (ref) {
                auto it = refImages.find(refName);
                if (it == refImages.end()) it = refImages.emplace(refName, images(byName.at(refName))).first;
                refImg = &it->second;
            }
            r.metrics = computeMetrics(spec, display, hdr, refImg ? &refImg->first : nullptr,
                                       refImg ? &refImg->second : nullptr);
            r.metricsKey = mkey;
            r.reference = refName;
            r.referenceHash = refHash;
            writeRecord(prepared[i].dir, prepared[i].spec->name, r);
        } catch (const std::exception& e) {
            fail(i, std::string("metrics: ") + e.what());
        }
    }

    // --- sequences (turntables): flicker, videos, previews ---------------------------------
    SequenceReport sequences;
    if (spec.sequence.enabled) {
        try {
            std::vector<SequenceFrame> frames;
            for (size_t i = 0; i < prepared.size(); ++i) {
                if (!records[i].valid || prepared[i].spec->isReference) continue;
                auto others = prepared[i].params;
                if (others.erase(spec.sequence.key) == 0) continue;
                frames.push_back({i, prepared[i].spec->group,
                                  sequencePosition(prepared[i].params.at(spec.sequence.key), prepared[i].spec->name),
                                  std::move(others), (fs::path(prepared[i].dir) / "out.png").string()});
            }
            sequences = writeSequenceReport(spec.sequence, frames, summary.outDir);
            for (const auto& [i, m] : sequences.metrics) records[i].metrics.insert(m.begin(), m.end());
            summary.failures.insert(summary.failures.end(), sequences.failures.begin(), sequences.failures.end());
        } catch (const std::exception& e) {
            summary.failures.push_back(std::string("sequence: ") + e.what());
        }
    }

    // --- metrics.csv: every render with a current record, in experiment order -----------
    std::string csv = joinCsv(csvHeader(spec));
    for (size_t i = 0; i < prepared.size(); ++i)
        if (records[i].valid) csv += joinCsv(csvRow(spec, prepared[i], records[i]));
    const std::string csvPath = (fs::path(summary.outDir) / "metrics.csv").string();
    writeTextAtomic(csvPath, csv);

    // --- montage -------------------------------------------------------------------------
    for (size_t i = 0; i < prepared.size(); ++i)
        if (records[i].valid && !records[i].note.empty()) notes.insert(records[i].note);
    std::string noteText;
    for (const auto& n : notes) noteText += (noteText.empty() ? "Note: " : "; ") + n;
    bool montageWritten = false;
    if (spec.montage.enabled) {
        MontageOptions mo;
        mo.title = spec.montage.title;
        mo.note = noteText;
        mo.columns = spec.montage.columns;
        mo.panelWidth = spec.montage.panelWidth;
        std::vector<MontagePanel> panels;
        std::vector<size_t> shown;
        for (size_t i = 0; i < prepared.size(); ++i)
            if (!prepared[i].spec->isReference) shown.push_back(i);
        const auto panelImage = [&](size_t i) {
            return records[i].valid ? readImage((fs::path(prepared[i].dir) / "out.png").string()) : Image();
        };
        if (!spec.montage.gridX.empty()) {
            // Columns and rows by value, in the order the values first appear; rows run
            // bottom to top so the grid reads like the heatmaps (origin lower left).
            std::vector<std::string> xs, ys;
            for (size_t i : shown) {
                const auto& pr = prepared[i].params;
                const std::string x = pr.count(spec.montage.gridX) ? pr.at(spec.montage.gridX) : "";
                const std::string y = pr.count(spec.montage.gridY) ? pr.at(spec.montage.gridY) : "";
                if (std::find(xs.begin(), xs.end(), x) == xs.end()) xs.push_back(x);
                if (std::find(ys.begin(), ys.end(), y) == ys.end()) ys.push_back(y);
            }
            std::reverse(ys.begin(), ys.end());
            mo.columnHeaders = xs;
            mo.rowHeaders = ys;
            mo.xLabel = spec.montage.gridX;
            mo.yLabel = spec.montage.gridY;
            panels.resize(xs.size() * ys.size());
            for (size_t i : shown) {
                const auto& pr = prepared[i].params;
                const auto c = size_t(std::find(xs.begin(), xs.end(), pr.count(spec.montage.gridX) ? pr.at(spec.montage.gridX) : "") - xs.begin());
                const auto r = size_t(std::find(ys.begin(), ys.end(), pr.count(spec.montage.gridY) ? pr.at(spec.montage.gridY) : "") - ys.begin());
                panels[r * xs.size() + c].image = panelImage(i);
            }
        } else {
            for (size_t k = 0; k < shown.size(); ++k) {
                const size_t i = shown[k];
                panels.push_back({panelImage(i), spec.montage.letters ? panelLetter(int(k)) : "",
                                  prepared[i].spec->caption});
            }
        }
        if (!panels.empty()) {
            std::string warning;
            const Image montage = renderMontage(panels, mo, &warning);
            writeImageAtomic(montage, (fs::path(summary.outDir) / "montage.png").string());
            montageWritten = true;
            if (!warning.empty()) summary.notes.push_back(warning);
        }
    }

    // --- plots ---------------------------------------------------------------------------
    std::vector<std::string> plotFiles;
    if (options.plots && !spec.plots.empty()) {
        fs::create_directories(fs::path(summary.outDir) / "plots");
        for (const auto& plot : spec.plots) {
            const std::string png = (fs::path(summary.outDir) / "plots" / (plot.name + ".png")).string();
            const std::string err = runPlot(csvPath, plot, png);
            if (err.empty()) {
                plotFiles.push_back("plots/" + plot.name + ".png");
            } else {
                summary.failures.push_back("plot " + plot.name + ": " + err);
                out << "FAILED plot " << plot.name << ": " << err << "\n";
            }
        }
    }

    // --- provenance.json -----------------------------------------------------------------
    const GitState git = gitState(repo.empty() ? sourceDir() : repo);
    {
        JsonWriter j;
        j.beginObject();
        j.field("experiment", spec.name).field("experiment_file", fs::absolute(spec.file).string());
        // The experiment file and its base file: what the variants' config hashes derive from.
        j.field("experiment_hash", fnv1a64(spec.baseInline ? spec.text : spec.text + "\n" + spec.baseText));
        j.field("base_file", fs::absolute(spec.baseFile).string());
        std::string sets;
        for (const auto& o : options.overrides) sets += (sets.empty() ? "" : " ") + o;
        j.field("overrides", sets).field("only", options.only).field("jobs", jobs);
        j.field("threads_per_render", threadsPerRender);
        j.key("data_root").beginObject();
        j.field("dir", dataRoot.dir).field("source", dataRoot.source).field("exists", dataRoot.exists);
        j.endObject();
        j.key("git").beginObject().field("commit", git.commit).field("dirty", git.dirty).endObject();
        j.field("started", started).field("finished", utcNow()).field("wall_s", msSince(t0) / 1e3);
        j.key("renders").beginObject();
        j.field("rendered", summary.rendered).field("copied", summary.copied).field("skipped", summary.skipped);
        j.field("failed", int(summary.failures.size()));
        j.endObject();
        j.key("datasets").beginObject();
        std::map<std::string, std::string> datasets;
        for (const auto& r : records)
            if (r.valid && !r.datasetSource.empty()) datasets[r.datasetSource] = r.datasetChecksum;
        for (const auto& [source, checksum] : datasets) j.field(source, checksum);
        j.endObject();
        j.key("volumes_loaded").beginObject();
        for (const auto& l : cache.loads()) {
            j.key(l.stats.source).beginObject();
            j.field("dims", std::to_string(l.geometry.dims[0]) + "x" + std::to_string(l.geometry.dims[1]) + "x" +
                                std::to_string(l.geometry.dims[2]));
            j.field("window_lo", l.stats.windowLo).field("window_hi", l.stats.windowHi);
            j.field("load_ms", l.loadMs).field("gradient_ms", l.gradientMs);
            j.endObject();
        }
        j.endObject();
        j.key("variants").beginObject();
        for (size_t i = 0; i < prepared.size(); ++i) {
            j.key(prepared[i].spec->name).beginObject();
            j.field("config_hash", prepared[i].hash).field("status", status[i]);
            j.endObject();
        }
        j.endObject();
        writeBuildAndMachine(j);
        j.endObject();
        writeTextAtomic((fs::path(summary.outDir) / "provenance.json").string(), j.str() + "\n");
    }

    // --- index.html ----------------------------------------------------------------------
    {
        std::ostringstream h;
        h << "<!DOCTYPE html>\n<html><head><meta charset=\"utf-8\"><title>" << html(spec.title)
          << "</title>\n<style>body{font-family:sans-serif;margin:2em;max-width:1400px}"
             "table{border-collapse:collapse;font-size:12px}td,th{border:1px solid #ccc;padding:2px 6px}"
             "img.thumb{width:96px}.note{color:#b00}img.wide{max-width:100%}</style></head><body>\n";
        h << "<h1>" << html(spec.title) << "</h1>\n";
        if (!spec.description.empty()) h << "<p>" << html(spec.description) << "</p>\n";
        for (const auto& n : notes) h << "<p class=\"note\">Note: " << html(n) << "</p>\n";
        h << "<p>Generated by <code>ibatm run " << html(spec.file) << "</code> at " << html(utcNow())
          << ", commit <code>" << html(git.commit.empty() ? "unknown" : git.commit) << "</code>"
          << (git.dirty ? " (with uncommitted changes)" : "") << "; see <a href=\"provenance.json\">provenance.json</a>"
          << " and <a href=\"metrics.csv\">metrics.csv</a>.</p>\n";
        if (montageWritten) h << "<h2>Montage</h2>\n<img class=\"wide\" src=\"montage.png\">\n";
        if (!sequences.sequences.empty()) h << "<h2>Sequences</h2>\n";
        for (const auto& s : sequences.sideBySide)
            h << "<figure><img class=\"wide\" src=\"" << html(s.preview) << "\"><figcaption>every variant"
              << html(s.condition.empty() ? "" : ", " + s.condition) << ": <a href=\"" << html(s.video)
              << "\">video</a></figcaption></figure>\n";
        for (const auto& s : sequences.sequences)
            h << "<figure style=\"display:inline-block\"><img src=\"" << html(s.preview) << "\"><figcaption>"
              << html(s.name) << ": <a href=\"" << html(s.video) << "\">video</a>, mean flicker "
              << (std::isfinite(s.meanFlicker) ? formatNumber("%.3f", s.meanFlicker) : "n/a") << "</figcaption></figure>\n";
        if (!plotFiles.empty()) {
            h << "<h2>Plots</h2>\n";
            for (const auto& f : plotFiles) h << "<img class=\"wide\" src=\"" << html(f) << "\">\n";
        }
        h << "<h2>Renders</h2>\n<table><tr><th>image</th>";
        const auto header = csvHeader(spec);
        for (const auto& c : header) h << "<th>" << html(c) << "</th>";
        h << "</tr>\n";
        for (size_t i = 0; i < prepared.size(); ++i) {
            if (!records[i].valid) continue;
            const std::string& name = prepared[i].spec->name;
            h << "<tr><td><a href=\"" << html(name) << "/out.png\"><img class=\"thumb\" src=\"" << html(name)
              << "/out.png\"></a></td>";
            for (const auto& c : csvRow(spec, prepared[i], records[i])) h << "<td>" << html(c) << "</td>";
            h << "</tr>\n";
        }
        h << "</table>\n";
        if (!summary.failures.empty()) {
            h << "<h2>Failures</h2><ul>";
            for (const auto& f : summary.failures) h << "<li class=\"note\">" << html(f) << "</li>";
            h << "</ul>\n";
        }
        h << "</body></html>\n";
        writeTextAtomic((fs::path(summary.outDir) / "index.html").string(), h.str());
    }

    summary.failed = int(summary.failures.size());
    summary.notes.insert(summary.notes.begin(), notes.begin(), notes.end());
    out << spec.name << ": " << summary.rendered << " rendered, " << summary.copied << " copied, "
        << summary.skipped << " up to date, " << summary.failed << " failed in " << formatDuration(msSince(t0) / 1e3)
        << " -> " << summary.outDir << "\n";
    return summary;
}

}  // namespace ibatm
