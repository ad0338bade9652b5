#include "experiments/explorer/explorer_session.h"

#include "core/batch_render.h"
#include "core/errors.h"
#include "core/measure_plugin.h"
#include "core/render_config.h"
#include "core/shared_walk.h"
#include "experiments/data_root.h"
#include "measures/register_builtin.h"

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <sstream>

namespace ibatm {

namespace {

namespace fs = std::filesystem;
using nlohmann::json;

std::string emit(const YAML::Node& n)
{
    YAML::Emitter e;
    e << n;
    return e.c_str();
}

/// The config's `volume.path` as a file `ibatm render` finds from any folder: `data:`
/// resolved against the data root (as `ibatm render` does), a relative path against the
/// config's folder.
void absoluteVolumePath(YAML::Node& root, const std::string& configPath, const std::string& dataRootOption)
{
    YAML::Node vol = root["volume"];
    if (!vol.IsMap() || !vol["path"].IsScalar()) return;
    const bool fromDataRoot = isDataPath(vol["path"].Scalar());
    resolveDataVolumePath(root, ConfigOrigin{configPath, {}}, dataRootOption, configPath, "--data-root DIR");
    fs::path file = vol["path"].Scalar();
    if (!fromDataRoot && file.is_relative()) file = fs::path(configPath).parent_path() / file;
    std::error_code ec;
    const fs::path absolute = fs::absolute(file, ec);
    vol["path"] = (ec ? file : absolute.lexically_normal()).string();
}

/// The same measures with the same weights (the frame asked for again, e.g. on a reload).
bool sameWeights(const CompositingSettings& a, const CompositingSettings& b)
{
    if (a.measures.size() != b.measures.size()) return false;
    const auto x = canonicalOrder(a.measures), y = canonicalOrder(b.measures);
    for (size_t i = 0; i < x.size(); ++i)
        if (measureKey(*x[i].measure) != measureKey(*y[i].measure) || x[i].weight != y[i].weight) return false;
    return true;
}

/// What each measure computes (measureKey), sorted.
std::vector<std::string> measureKeys(const CompositingSettings& c)
{
    std::vector<std::string> keys;
    for (const auto& m : c.measures) keys.push_back(measureKey(*m.measure));
    std::sort(keys.begin(), keys.end());
    return keys;
}

/// A JSON value as the text of `--set KEY=TEXT`.
std::string valueText(const std::string& key, const json& v)
{
    if (v.is_string()) return v.get<std::string>();
    if (v.is_boolean()) return v.get<bool>() ? "true" : "false";
    if (v.is_number_integer() || v.is_number_unsigned()) return v.dump();
    if (v.is_number_float()) {
        std::ostringstream os;
        os.precision(17);
        os << v.get<double>();
        return os.str();
    }
    // A list of numbers (thresholds, points) as its JSON text, which is YAML.
    const auto isNumber = [](const json& e) { return e.is_number(); };
    const auto isRow = [&](const json& e) { return e.is_array() && std::all_of(e.begin(), e.end(), isNumber); };
    if (v.is_array() && (std::all_of(v.begin(), v.end(), isNumber) || std::all_of(v.begin(), v.end(), isRow)))
        return v.dump();
    throw UsageError("--set " + key + ": a value must be a number, a string, a boolean or a list of numbers");
}

/// Sections a request may not set: they name files.
void requireParameter(const std::string& key)
{
    const std::string top = key.substr(0, key.find('.'));
    if (top == "volume" || top == "output" || top == "plugins")
        throw UsageError("--set " + key + ": the explorer sets parameters only; \"" + top +
                         "\" names files and is fixed by the config it was started with");
}

/// Reads what loadRenderJob reads, in its order, without loading the volume.
ExploreFrame parseFrame(YAML::Node root, std::shared_ptr<const ConfigOrigin> origin, const MeasureRegistry& registry)
{
    ParamDict dict(root, origin);
    ExploreFrame f;
    f.settings = parseRenderSettings(dict, registry);
    parseOutputSettings(dict);
    dict.getStrings("plugins", {});
    dict.markRead("volume");
    dict.checkUnused({"volume"});
    f.resolved = dict.resolved();
    f.resolved.remove("volume");
    return f;
}

void requireSizes(const ParamDict& camera, const ExploreFrame& f, double diagonalVoxels)
{
    const auto& c = f.settings.camera;
    const long long pixels = static_cast<long long>(c.width) * c.height;
    if (pixels > kExploreMaxPixels)
        throw camera.error("width", "the explorer renders at most " + std::to_string(kExploreMaxPixels) +
                                        " pixels, got " + std::to_string(c.width) + " x " + std::to_string(c.height));
    const double samples = double(pixels) * (diagonalVoxels / f.settings.sampling.step + 1);
    if (samples > kExploreMaxSamples) {
        std::ostringstream os;
        os << "this step at " << c.width << " x " << c.height << " takes about " << samples
           << " samples; the explorer renders at most " << kExploreMaxSamples;
        throw camera.error("width", os.str());
    }
}

/// A YAML scalar as JSON: a boolean, a number, else the text.
json scalarJson(const std::string& text)
{
    if (text == "true") return true;
    if (text == "false") return false;
    char* end = nullptr;
    const double v = std::strtod(text.c_str(), &end);
    if (!text.empty() && end == text.c_str() + text.size() && std::isfinite(v)) return v;
    return text;
}

json nodeJson(const YAML::Node& n)
{
    if (n.IsSequence()) {
        json a = json::array();
        for (const auto& e : n) a.push_back(nodeJson(e));
        return a;
    }
    if (n.IsMap()) {
        json o = json::object();
        for (const auto& kv : n) o[kv.first.Scalar()] = nodeJson(kv.second);
        return o;
    }
    return n.IsScalar() ? scalarJson(n.Scalar()) : json();
}

/// The resolved config as dotted key → value, the form requests use.
void flatten(const YAML::Node& n, const std::string& prefix, json& out)
{
    for (const auto& kv : n) {
        const std::string key = prefix.empty() ? kv.first.Scalar() : prefix + "." + kv.first.Scalar();
        if (kv.second.IsMap() && kv.second.size() > 0)
            flatten(kv.second, key, out);
        else
            out[key] = nodeJson(kv.second);
    }
}

}  // namespace

ExplorerSession::ExplorerSession(const std::string& configPath, const std::string& dataRootOption)
    : mConfigPath(configPath), mRegistry(measureRegistryWithPlugins(configPlugins(configPath, {})))
{
    mBase = loadYamlFile(configPath);
    absoluteVolumePath(mBase, configPath, dataRootOption);
    const std::string base = fs::path(configPath).parent_path().string();
    mBaseDir = base.empty() ? "." : base;
    auto origin = std::make_shared<ConfigOrigin>();
    origin->file = configPath;
    RenderJob job = loadRenderJob(YAML::Clone(mBase), origin, mBaseDir, mRegistry);
    mVolumeResolved = YAML::Clone(job.resolved["volume"]);
    mBaseResolved = YAML::Clone(job.resolved);
    mBaseResolved.remove("volume");
    mVolume = std::move(job.volume);
    // What any frame may need, once, before the first request: gradients (thresholds,
    // shading, most measures) and the macro cells for skipping.
    mVolume.computeGradients();
    mVolume.buildMacroGrid();
    // And every measure's own precomputation (Measure::bind), here rather than in the
    // first request that names it: the first neighbourhood (every measure) spent ~250 ms
    // binding on the engine CT, a stretch the render lock is held and no frame can stop.
    for (const auto& name : mRegistry.names()) {
        try {
            bound(parseLocked(json{{"compositing.weights." + name, 1.0}}));
        } catch (const Error&) {
            // not available without parameters (info() says why)
        }
    }
}

ExploreFrame ExplorerSession::parse(const json& set) const
{
    const std::lock_guard lock(mParseLock);
    return parseLocked(set);
}

YAML::Node ExplorerSession::setYaml(const json& set)
{
    YAML::Node out(YAML::NodeType::Map);
    for (const auto& [key, value] : set.items()) out[key] = YAML::Load(valueText(key, value));
    return out;
}

ExploreFrame ExplorerSession::parseLocked(const json& set) const
{
    if (!set.is_object()) throw UsageError("the parameters must be an object of dotted keys");
    YAML::Node root = YAML::Clone(mBase);
    auto origin = std::make_shared<ConfigOrigin>();
    origin->file = mConfigPath;
    for (const auto& [key, value] : set.items()) {
        requireParameter(key);
        applyOverride(root, key + "=" + valueText(key, value), *origin);
    }
    ExploreFrame f = parseFrame(root, origin, mRegistry);
    ParamDict camera(root["camera"], origin, "camera");
    requireSizes(camera, f, mVolume.geometry().diagonal() / mVolume.geometry().minSpacing());
    return f;
}

RenderSettings ExplorerSession::bound(const ExploreFrame& frame)
{
    RenderSettings s = frame.settings;
    mBound.bind(mVolume, s, [&](const std::string& name) {
        const YAML::Node& resolved = frame.resolved;  // const: a lookup adds no key
        const YAML::Node params = resolved["compositing"]["measures"][name];
        return params ? emit(params) : std::string();
    });
    return s;
}

RenderResult ExplorerSession::render(const ExploreFrame& frame, bool recomposite, std::vector<std::string>* recorded)
{
    if (recorded) recorded->clear();
    const RenderSettings s = bound(frame);
    if (!recomposite || !WeightCache::recordable(s)) return ibatm::render(mVolume, s);
    std::optional<RenderStats> walked;
    if (!mRecorded || !mRecorded->serves(s)) {
        const bool weightsMoved =
            mLastFull && WeightCache::sameButWeights(*mLastFull, s) && !sameWeights(mLastFull->compositing, s.compositing);
        mLastFull = s;
        mLastFull->cancel = {};
        if (!weightsMoved || !recordFrame(s)) return ibatm::render(mVolume, s);
        walked = mRecorded->recording();
    }
    RenderResult r = mRecorded->composite(s);
    if (walked) {  // this frame's time and samples are its walk's too
        r.stats.renderMs += walked->renderMs;
        r.stats.samplesEvaluated = walked->samplesEvaluated;
    }
    if (recorded) *recorded = recordedNames();
    return r;
}

std::vector<std::string> ExplorerSession::record(const ExploreFrame& frame)
{
    const RenderSettings s = bound(frame);
    if (!WeightCache::recordable(s) || ((!mRecorded || !mRecorded->serves(s)) && !recordFrame(s))) return {};
    return recordedNames();
}

std::vector<std::string> ExplorerSession::recordedNames() const
{
    std::vector<std::string> names;
    for (const auto& m : mRecorded->measures()) names.push_back(m.measure->info().name);
    return names;
}

bool ExplorerSession::recordFrame(const RenderSettings& s)
{
    // A frame whose runs did not fit is not tried again while only its weights move.
    if (mTooLarge && WeightCache::sameButWeights(*mTooLarge, s) &&
        measureKeys(mTooLarge->compositing) == measureKeys(s.compositing))
        return false;
    mRecorded.reset();  // its memory first
    mRecorded = WeightCache::record(mVolume, s, kExploreMaxRecordedBytes);
    if (!mRecorded && !s.cancel.raised()) {  // else superseded: nothing is known
        mTooLarge = s;
        mTooLarge->cancel = {};
    }
    return mRecorded.has_value();
}

std::vector<RenderResult> ExplorerSession::renderMany(const std::vector<ExploreFrame>& frames)
{
    std::vector<RenderSettings> settings;
    for (const auto& f : frames) settings.push_back(bound(f));
    return renderBatch(mVolume, settings);
}

std::string ExplorerSession::configYaml(const ExploreFrame& frame) const
{
    const std::lock_guard lock(mParseLock);
    YAML::Node doc(YAML::NodeType::Map);
    doc["volume"] = YAML::Clone(mVolumeResolved);
    for (const auto& kv : frame.resolved) doc[kv.first.Scalar()] = YAML::Clone(kv.second);
    return "# Saved by ibatm explore from " + fs::path(mConfigPath).filename().string() +
           "; `ibatm render` of this file reproduces the frame.\n" + emit(doc) + "\n";
}

json ExplorerSession::info() const
{
    const std::lock_guard lock(mParseLock);
    json measures = json::array();
    for (const auto& name : mRegistry.names()) {
        const MeasureInfo& mi = mRegistry.info(name);
        json m = {{"name", name}, {"description", mi.description}, {"origin", mRegistry.origin(name)}};
        // A measure that reads neither s nor g (depth, position) has δ of a step's share
        // of the ray: its weights run to the hundreds, so it gets a logarithmic slider.
        const bool log = (mi.needs & (kNeedValue | kNeedGradient)) == 0;
        m["scale"] = log ? "log" : "linear";
        m["min"] = log ? 0.1 : 0.0;
        m["max"] = log ? 1000.0 : 4.0;
        try {
            parseLocked(json{{"compositing.weights." + name, 1.0}});
            m["available"] = true;
        } catch (const Error& e) {
            m["available"] = false;
            m["reason"] = e.what();
        }
        measures.push_back(m);
    }
    json dotted = json::object();
    flatten(mBaseResolved, "", dotted);
    const auto& g = mVolume.geometry();
    return {{"config", fs::path(mConfigPath).filename().string()},
            {"measures", measures},
            {"modes", modeNames()},
            {"base", dotted},
            {"volume", {{"dims", {g.dims[0], g.dims[1], g.dims[2]}}}},
            {"limits", {{"pixels", kExploreMaxPixels}, {"samples", kExploreMaxSamples}}}};
}

}  // namespace ibatm
