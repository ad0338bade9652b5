#include "core/render_config.h"

#include "core/memory_limit.h"
#include "core/yaml_keys.h"

#include <chrono>
#include <cmath>
#include <limits>
#include <filesystem>
#include <fstream>
#include <sstream>

namespace ibatm {

namespace {

namespace fs = std::filesystem;

/// The fast path computes in float: a weight above FLT_MAX would become +Inf there,
/// and +Inf · δ = NaN wherever δ = 0 (tests/stress/numerical_stress_test.cpp).
constexpr double kMaxWeight = double(std::numeric_limits<float>::max());

/// Colours (and opacities before opacity_scale) a transfer function may give: c_dst
/// sums up to one colour per sample (β can reset α_dst), times the shading gain
/// (≤ 2·10^3 + 10^3), over up to 10^8 samples, so 10^6 keeps every image finite in float.
constexpr double kMaxColour = 1e6;

/// Memory a render needs per pixel: the RGBA float image, its RGB display image and
/// one float plane (the metrics' and tone map's working copies).
constexpr double kBytesPerPixel = (4 + 3 + 1) * sizeof(float);

void requireRange(ParamDict& d, const std::string& key, double v, double lo, double hi,
                  bool loOpen = false)
{
    const bool below = loOpen ? !(v > lo) : v < lo;
    if (below || v > hi) {
        std::ostringstream os;
        os << v << " is out of range; expected " << (loOpen ? "(" : "[") << lo << ", " << hi << "]";
        throw d.error(key, os.str());
    }
}

std::array<double, 2> readRange(ParamDict& d, const std::string& key)
{
    const auto v = d.getDoubles(key, {0.0, 1.0}, 2);
    if (v[0] > v[1]) throw d.error(key, "the lower bound is above the upper bound");
    return {v[0], v[1]};
}

CameraSettings parseCamera(ParamDict& c)
{
    CameraSettings cam;
    const std::string type = c.getChoice("type", "axis", {"axis", "orbit"});
    cam.type = type == "axis" ? CameraSettings::Type::Axis : CameraSettings::Type::Orbit;
    const std::string axis = c.getChoice("axis", "+z", {"+x", "-x", "+y", "-y", "+z", "-z"});
    cam.axisSign = axis[0] == '+' ? +1 : -1;
    cam.axis = axis[1] - 'x';
    cam.azimuth = c.getDouble("azimuth", 30.0);
    cam.elevation = c.getDouble("elevation", 20.0);
    requireRange(c, "elevation", cam.elevation, -90, 90);
    const std::string proj = c.getChoice("projection", "orthographic", {"orthographic", "perspective"});
    cam.perspective = proj == "perspective";
    cam.fov = c.getDouble("fov", 30.0);
    requireRange(c, "fov", cam.fov, 0, 179, true);
    cam.zoom = c.getDouble("zoom", 1.0);
    requireRange(c, "zoom", cam.zoom, 0, 1e6, true);
    cam.roll = c.getDouble("roll", 0.0);
    requireRange(c, "roll", cam.roll, -360, 360);
    cam.width = c.getInt("width", 512);
    cam.height = c.getInt("height", 512);
    requireRange(c, "width", cam.width, 1, 32768);
    requireRange(c, "height", cam.height, 1, 32768);
    // The HDR image, its display copy and a float plane per pixel at least: refused
    // here rather than failing to allocate them mid-run.
    const double bytes = double(cam.width) * double(cam.height) * kBytesPerPixel;
    if (bytes > double(memoryLimitBytes()))
        throw c.error("height", std::to_string(cam.width) + " × " + std::to_string(cam.height) + " pixels need " +
                                    formatBytes(bytes) + " for the images, more than the " +
                                    formatBytes(double(memoryLimitBytes())) + " this process may use");
    return cam;
}

TransferFunction parseTransfer(ParamDict& t)
{
    TransferFunction tf;
    t.getChoice("preset", "ramp", {"ramp"});
    tf.opacityScale = t.getDouble("opacity_scale", 1.0);
    requireRange(t, "opacity_scale", tf.opacityScale, 0, 1e9);
    const auto rows = t.getRows("points", 5);
    for (size_t i = 0; i < rows.size(); ++i) {
        const auto& r = rows[i];
        for (size_t k = 1; k < 5; ++k) {
            if (r[k] < 0) throw t.error("points", "colour and opacity must be ≥ 0 (row " + std::to_string(i + 1) + ")");
            if (r[k] > kMaxColour) {
                std::ostringstream os;
                os << "colour and opacity must be at most " << kMaxColour << " (row " << i + 1 << ")";
                throw t.error("points", os.str());
            }
        }
        if (i > 0 && r[0] < rows[i - 1][0])
            throw t.error("points", "values must be in increasing order (row " + std::to_string(i + 1) + ")");
        tf.points.push_back({r[0], r[1], r[2], r[3], r[4]});
    }
    if (!rows.empty() && rows.size() < 2) throw t.error("points", "needs at least two points");
    ParamDict& th = t.child("thresholds");
    const auto in = readRange(th, "intensity");
    const auto gr = readRange(th, "gradient");
    tf.intensityLo = in[0], tf.intensityHi = in[1];
    tf.gradientLo = gr[0], tf.gradientHi = gr[1];
    return tf;
}

Shading parseShading(ParamDict& s)
{
    Shading sh;
    sh.enabled = s.getBool("enabled", false);
    sh.ambient = s.getDouble("ambient", sh.ambient);
    sh.diffuse = s.getDouble("diffuse", sh.diffuse);
    sh.specular = s.getDouble("specular", sh.specular);
    sh.shininess = s.getDouble("shininess", sh.shininess);
    // Checked on the values read: reading a key again with another default would
    // record that default in the resolved config (ambient 0 instead of 0.3).
    requireRange(s, "ambient", sh.ambient, 0, 1e3);
    requireRange(s, "diffuse", sh.diffuse, 0, 1e3);
    requireRange(s, "specular", sh.specular, 0, 1e3);
    requireRange(s, "shininess", sh.shininess, 0, 1e4);
    return sh;
}

CompositingSettings parseCompositing(ParamDict& c, const MeasureRegistry& registry)
{
    CompositingSettings comp;
    const std::string mode = c.getChoice("mode", "ibatm", modeNames());
    comp.mode = Mode(std::find(modeNames().begin(), modeNames().end(), mode) - modeNames().begin());
    comp.gamma = c.getDouble("gamma", 0.0);
    requireRange(c, "gamma", comp.gamma, -1, 1);
    comp.midaBlend = c.getChoice("mida_blend", "post", {"post", "in_loop"}) == "post" ? MidaBlend::Post
                                                                                    : MidaBlend::InLoop;
    comp.attenuation = c.getDouble("attenuation", 0.05);
    requireRange(c, "attenuation", comp.attenuation, 0, 1e6);

    // Weights: a map of measure name → weight ≥ 0. Absent means the paper's MIDA measure.
    const bool given = c.has("weights");
    ParamDict& w = c.child("weights");
    ParamDict& params = c.child("measures");  // optional per-measure parameters
    std::vector<std::string> names = w.keys();
    if (!given) names = {"max_intensity"};
    for (const auto& name : names) {
        if (!registry.contains(name)) {
            std::string msg = "unknown measure";
            const std::string near = nearestName(name, registry.names());
            if (!near.empty()) msg += "; did you mean \"" + near + "\"?";
            msg += " Registered measures: " + joinNames(registry.names());
            throw w.error(name, msg);
        }
        const double weight = given ? w.getDouble(name, 0.0) : 1.0;
        if (!given) w.getDouble(name, 1.0);  // record the default in the resolved config
        if (weight < 0) throw w.error(name, "weights must be ≥ 0, got " + std::to_string(weight));
        if (weight > kMaxWeight) {
            std::ostringstream os;
            os << "weights must be at most " << kMaxWeight << " (the largest float), got " << weight;
            throw w.error(name, os.str());
        }
        ParamDict& mp = params.child(name);
        auto measure = registry.create(name, mp);
        if (weight > 0) comp.measures.push_back({std::move(measure), weight});
    }
    return comp;
}

}  // namespace

YAML::Node loadYamlFile(const std::string& path)
{
    std::ifstream in(path, std::ios::binary);
    if (!in) throw IoError(path, "cannot open the config file");
    std::stringstream buf;
    buf << in.rdbuf();
    try {
        YAML::Node root = YAML::Load(buf.str());
        checkDuplicateKeys(root, path);
        if (root.IsNull()) return YAML::Node(YAML::NodeType::Map);
        if (!root.IsMap()) throw ConfigError({path, 1, 1}, "", "a config must be a map of sections");
        return root;
    } catch (const YAML::ParserException& e) {
        throw ConfigError({path, e.mark.line + 1, e.mark.column + 1}, "", "YAML syntax error: " + e.msg);
    }
}

void applyOverride(YAML::Node& root, const std::string& assignment, ConfigOrigin& origin)
{
    const size_t eq = assignment.find('=');
    if (eq == std::string::npos || eq == 0)
        throw UsageError("--set expects KEY=VALUE (a dotted key), got \"" + assignment + "\"");
    const std::string key = assignment.substr(0, eq);
    const std::string text = assignment.substr(eq + 1);
    YAML::Node value;
    try {
        value = YAML::Load(text);
    } catch (const YAML::ParserException& e) {
        throw UsageError("--set " + key + ": the value is not valid YAML: " + e.msg);
    }
    std::vector<std::string> parts;
    std::stringstream ss(key);
    for (std::string p; std::getline(ss, p, '.');) {
        if (p.empty()) throw UsageError("--set: malformed key \"" + key + "\"");
        parts.push_back(p);
    }
    // Walk down by fresh handles: yaml-cpp's operator[] on a copy shares the node.
    std::vector<YAML::Node> chain{root};
    for (size_t i = 0; i + 1 < parts.size(); ++i) {
        YAML::Node next = chain.back()[parts[i]];
        if (next.IsDefined() && !next.IsNull() && !next.IsMap())
            throw UsageError("--set " + key + ": \"" + parts[i] + "\" is not a map in the config");
        if (!next.IsDefined() || next.IsNull()) chain.back()[parts[i]] = YAML::Node(YAML::NodeType::Map);
        chain.push_back(chain.back()[parts[i]]);
    }
    chain.back()[parts.back()] = value;
    origin.overridden.insert(key);
}

RenderSettings parseRenderSettings(ParamDict& root, const MeasureRegistry& registry)
{
    RenderSettings s;
    s.camera = parseCamera(root.child("camera"));

    ParamDict& samp = root.child("sampling");
    s.sampling.step = samp.getDouble("step", 1.0);
    requireRange(samp, "step", s.sampling.step, 1e-4, 1e4);
    s.sampling.offset = samp.getDouble("offset", 0.5);
    if (s.sampling.offset < 0 || s.sampling.offset >= 1)
        throw samp.error("offset", "must be in [0, 1)");
    s.sampling.jitter = samp.getBool("jitter", false);
    const int seed = samp.getInt("seed", 0);
    s.sampling.seed = uint64_t(int64_t(seed));
    s.precision = samp.getChoice("precision", "float", {"float", "double"}) == "float" ? Precision::Float
                                                                                     : Precision::Double;
    s.skipping = samp.getBool("skipping", true);

    s.transfer = parseTransfer(root.child("transfer_function"));
    s.shading = parseShading(root.child("shading"));
    s.compositing = parseCompositing(root.child("compositing"), registry);

    ParamDict& tm = root.child("tonemap");
    s.tonemap.brightness = tm.getDouble("brightness", 1.0);
    s.tonemap.contrast = tm.getDouble("contrast", 1.0);
    s.tonemap.gamma = tm.getDouble("gamma", 1.0);
    requireRange(tm, "brightness", s.tonemap.brightness, 0, 1e6);
    requireRange(tm, "contrast", s.tonemap.contrast, 0, 1e6);
    requireRange(tm, "gamma", s.tonemap.gamma, 0, 100, true);
    return s;
}

OutputSettings parseOutputSettings(ParamDict& root)
{
    ParamDict& o = root.child("output");
    OutputSettings out;
    out.hdr = o.getString("hdr", out.hdr);
    out.ldr = o.getString("ldr", out.ldr);
    if (!out.hdr.empty() && fs::path(out.hdr).extension() != ".exr")
        throw o.error("hdr", "the HDR output must be an .exr file");
    if (!out.ldr.empty() && fs::path(out.ldr).extension() != ".png")
        throw o.error("ldr", "the display output must be a .png file");
    return out;
}

RenderJob loadRenderJob(YAML::Node root, std::shared_ptr<const ConfigOrigin> origin, const std::string& baseDir,
                        const MeasureRegistry& registry, SourceChecksum checksum)
{
    RenderJob job;
    job.configPath = origin->file;
    ParamDict dict(root, origin);
    job.settings = parseRenderSettings(dict, registry);
    job.output = parseOutputSettings(dict);
    // Loaded into the registry before this parse (core/measure_plugin.h); kept in the
    // resolved config so that a rerun loads the same plugins.
    dict.getStrings("plugins", {});
    if (!dict.has("volume")) throw dict.error("volume", "is required (a path or a generator)");
    dict.markRead("volume");
    dict.checkUnused({"volume"});  // report typos before a possibly long load
    ParamDict& vol = dict.child("volume");
    const auto start = std::chrono::steady_clock::now();
    job.volume = loadVolume(vol, baseDir, checksum);
    job.loadMs = std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - start).count();
    dict.checkUnused();
    job.resolved = dict.resolved();
    return job;
}

RenderJob loadRenderJob(const std::string& path, const std::vector<std::string>& overrides,
                        const MeasureRegistry& registry)
{
    YAML::Node root = loadYamlFile(path);
    auto origin = std::make_shared<ConfigOrigin>();
    origin->file = path;
    for (const auto& o : overrides) applyOverride(root, o, *origin);
    const std::string base = fs::path(path).parent_path().string();
    return loadRenderJob(root, origin, base.empty() ? "." : base, registry);
}

}  // namespace ibatm
