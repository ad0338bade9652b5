// `ibatm render CONFIG.yaml [--set KEY=VALUE]... [--stats FILE.json] [--threads N]`
// (SPEC §8): load, check every output can be written, render, then write the files.
// Nothing is written before the render has succeeded, and the outputs are committed
// together (OutputBatch): a failure while writing any of them leaves every old result
// in place. SIGINT/SIGTERM remove the temporaries and exit with kExitInterrupted.
#include "experiments/commands.h"

#include "core/huge_page_allocator.h"
#include "core/image_io.h"
#include "core/measure_plugin.h"
#include "core/render_config.h"
#include "core/renderer.h"
#include "core/tonemap.h"
#include "experiments/data_root.h"
#include "experiments/json_writer.h"
#include "experiments/stats_file.h"
#include "measures/register_builtin.h"

#include <signal.h>
#include <unistd.h>

#include <cmath>
#include <cstring>
#include <filesystem>
#include <iostream>

namespace ibatm {

namespace {

const char* kRenderUsage = R"(Usage: ibatm render CONFIG.yaml [options]

Renders one config (SPEC §8) to an HDR EXR and a tone-mapped PNG.

Options:
  --set KEY=VALUE    override a config value; KEY is dotted, VALUE is YAML
                     (e.g. --set compositing.weights.depth=50); may repeat
  --stats FILE.json  also write render_ms, load_ms, threads, width, height, rays,
                     samples_nominal, samples_evaluated, gradient_layout, volume_bytes
  --threads N        worker threads (default: every core); the image does not change
  --memory-budget M  memory for a dense volume and its gradients (volume.memory_budget:
                     bytes, 512MiB, 8GiB, or 40% of physical memory; default 50%): the
                     packed gradient layout where it fits, else gradients from the
                     voxels' stencil (volume.gradients: auto | packed | stencil)
  --data-root DIR    where `data:` volume paths point (default: $IBATM_DATA, else
                     ../shared/data beside the repository)
  --quiet            print nothing on success
  --help             this text

Paths: the volume path and the config's `plugins:` (measure plugins to load) are
relative to the config file; output paths are relative to the current directory.
Plugins in the folders of IBATM_PLUGIN_PATH are loaded too (see measures/README.md). Exit codes: see ibatm --help.
)";

struct RenderArgs {
    std::string config;
    std::vector<std::string> overrides;
    std::string stats;
    std::string dataRoot;
    int threads = 0;
    bool quiet = false;
};

RenderArgs parseArgs(const Args& args)
{
    RenderArgs r;
    for (size_t i = 0; i < args.size(); ++i) {
        const std::string& a = args[i];
        auto next = [&](const char* what) -> const std::string& {
            if (i + 1 >= args.size()) throw UsageError(a + " expects " + what);
            return args[++i];
        };
        if (a == "--set") {
            r.overrides.push_back(next("KEY=VALUE"));
        } else if (a.rfind("--set=", 0) == 0) {
            r.overrides.push_back(a.substr(6));
        } else if (a == "--stats") {
            r.stats = next("a file name");
        } else if (a == "--threads") {
            const std::string& n = next("a number");
            try {
                size_t used = 0;
                r.threads = std::stoi(n, &used);
                if (used != n.size() || r.threads < 1) throw std::invalid_argument(n);
            } catch (const std::exception&) {
                throw UsageError("--threads expects a positive integer, got \"" + n + "\"");
            }
        } else if (a == "--memory-budget") {
            r.overrides.push_back("volume.memory_budget=" + next("a memory size (e.g. 8GiB)"));
        } else if (a == "--data-root") {
            r.dataRoot = next("a folder");
        } else if (a == "--quiet") {
            r.quiet = true;
        } else if (!a.empty() && a[0] == '-') {
            throw UsageError("unknown option \"" + a + "\" for render; see ibatm render --help");
        } else if (r.config.empty()) {
            r.config = a;
        } else {
            throw UsageError("render takes one config file; got also \"" + a + "\"");
        }
    }
    if (r.config.empty()) throw UsageError("render needs a CONFIG.yaml; see ibatm render --help");
    return r;
}

/// The temporaries an interrupt must remove, fixed-size so the handler needs no
/// allocation (only async-signal-safe calls: unlink, _exit).
constexpr int kMaxTemporaries = 4;
char gTemporaries[kMaxTemporaries][4096];
volatile sig_atomic_t gTemporaryCount = 0;

extern "C" void onInterrupt(int)
{
    for (sig_atomic_t i = 0; i < gTemporaryCount; ++i) ::unlink(gTemporaries[i]);
    ::_exit(kExitInterrupted);
}

/// Installs onInterrupt for SIGINT and SIGTERM, naming the temporaries of @a outputs.
void handleInterrupts(const std::vector<std::string>& outputs)
{
    gTemporaryCount = 0;
    for (const auto& o : outputs) {
        const std::string tmp = temporaryPathFor(o);
        if (tmp.size() >= sizeof gTemporaries[0] || gTemporaryCount >= kMaxTemporaries)
            throw IoError(o, "output path is too long");
        std::memcpy(gTemporaries[gTemporaryCount], tmp.c_str(), tmp.size() + 1);
        gTemporaryCount = gTemporaryCount + 1;
    }
    struct sigaction sa {};
    sa.sa_handler = onInterrupt;
    sigemptyset(&sa.sa_mask);
    for (const int sig : {SIGINT, SIGTERM}) ::sigaction(sig, &sa, nullptr);
}

/// Blocks SIGINT and SIGTERM while alive: the renames of a commit are not interrupted
/// half-way (an interrupt then arrives after them, with nothing left to remove).
class InterruptBlock {
public:
    InterruptBlock()
    {
        sigset_t set;
        sigemptyset(&set);
        sigaddset(&set, SIGINT);
        sigaddset(&set, SIGTERM);
        ::pthread_sigmask(SIG_BLOCK, &set, &mOld);
    }
    ~InterruptBlock() { ::pthread_sigmask(SIG_SETMASK, &mOld, nullptr); }
    InterruptBlock(const InterruptBlock&) = delete;
    InterruptBlock& operator=(const InterruptBlock&) = delete;

private:
    sigset_t mOld;
};

/// Loads the config with `data:` volume paths resolved against the data root (as
/// `ibatm run` does); a missing file is a config error naming the key's line (a single
/// render has no fallback volume to put in its place).
RenderJob loadRenderJob(const std::string& path, const std::vector<std::string>& overrides,
                        const MeasureRegistry& registry, const std::string& dataRootOption)
{
    YAML::Node root = loadYamlFile(path);
    auto origin = std::make_shared<ConfigOrigin>();
    origin->file = path;
    for (const auto& o : overrides) applyOverride(root, o, *origin);
    resolveDataVolumePath(root, *origin, dataRootOption, path, "--data-root DIR");
    const std::string base = std::filesystem::path(path).parent_path().string();
    // A single render writes no provenance: its volume's files need no digest.
    return loadRenderJob(root, origin, base.empty() ? "." : base, registry, SourceChecksum::Skip);
}

/// The image must be finite: a NaN here is a bug, never something to write.
void requireFinite(const Image& img)
{
    for (const float v : img.pixels)
        if (!std::isfinite(v)) throw std::logic_error("the render produced a non-finite value");
}

}  // namespace

int runRenderCommand(const Args& args)
{
    for (const auto& a : args)
        if (a == "--help" || a == "-h") {
            std::cout << kRenderUsage;
            return kExitOk;
        }
    const RenderArgs ra = parseArgs(args);
    expectOneRender();
    const MeasureRegistry registry = measureRegistryWithPlugins(configPlugins(ra.config, ra.overrides));
    RenderJob job = loadRenderJob(ra.config, ra.overrides, registry, ra.dataRoot);
    job.settings.threads = ra.threads;

    // Fail before rendering, not after, when an output cannot be written.
    if (!job.output.hdr.empty()) checkWritable(job.output.hdr);
    if (!job.output.ldr.empty()) checkWritable(job.output.ldr);
    if (!ra.stats.empty()) checkStatsWritable(ra.stats);
    std::vector<std::string> outputs;
    for (const std::string* o : std::initializer_list<const std::string*>{&job.output.hdr, &job.output.ldr, &ra.stats})
        if (!o->empty()) outputs.push_back(*o);
    handleInterrupts(outputs);

    const RenderResult result = renderOnce(std::move(job.volume), job.settings);
    requireFinite(result.image);

    // Two phases: every temporary, then every rename.
    OutputBatch batch;
    if (!job.output.hdr.empty()) batch.addImage(result.image, job.output.hdr);
    if (!job.output.ldr.empty()) {
        const auto& tm = job.settings.tonemap;
        batch.addImage(toneMap(result.image, tm.brightness, tm.contrast, tm.gamma), job.output.ldr);
    }
    if (!ra.stats.empty()) batch.addText(statsJson(result.stats, job.loadMs), ra.stats);
    {
        const InterruptBlock block;
        batch.commit();
    }

    if (!ra.quiet) {
        const auto& s = result.stats;
        const double msps = s.renderMs > 0 ? double(s.samplesEvaluated) / (s.renderMs * 1e3) : 0.0;
        std::cout << "ibatm: " << s.width << "x" << s.height << " " << modeName(job.settings.compositing.mode)
                  << " in " << s.renderMs << " ms (" << s.samplesEvaluated << " samples, " << msps
                  << " M/s, " << s.threads << " threads)";
        if (!job.output.hdr.empty()) std::cout << " -> " << job.output.hdr;
        if (!job.output.ldr.empty()) std::cout << ", " << job.output.ldr;
        std::cout << "\n";
    }
    return kExitOk;
}

}  // namespace ibatm
