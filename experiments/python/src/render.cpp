// ibatm.render and ibatm.render_batch: a config (with overrides) over a Volume, the GIL
// released while rendering; the images are the command line's bits.
#include "render.h"

#include "config_source.h"
#include "core/batch_render.h"
#include "core/errors.h"
#include "core/tonemap.h"
#include "experiments/stats_file.h"
#include "images.h"
#include "python_measure.h"
#include "volume.h"
#include "yaml_convert.h"

#include <pybind11/stl.h>

#include <chrono>
#include <cmath>
#include <cstring>
#include <optional>

namespace py = pybind11;

namespace ibatm::python {

namespace {

using Overrides = std::vector<std::pair<std::string, py::object>>;

py::dict statsDict(const RenderStats& s, double loadMs)
{
    py::dict d;  // the keys of `ibatm render --stats`
    for (const auto& f : statsFields(s, loadMs)) std::visit([&](const auto& v) { d[f.key] = v; }, f.value);
    return d;
}

/// One render's outputs, made with the GIL released.
struct Rendered {
    Image hdr;
    RenderStats stats;
    ToneMapSettings tonemap;
};

/// Whether every value is finite (not Inf, not NaN: not all exponent bits set). Without
/// branches, so that it vectorises: std::isfinite per value took 0.5 ms of a 512² image.
bool allFinite(const float* values, size_t n)
{
    uint32_t nonFinite = 0;
    for (size_t i = 0; i < n; ++i) {
        uint32_t bits;
        std::memcpy(&bits, &values[i], sizeof bits);
        nonFinite |= uint32_t((bits & 0x7f800000u) == 0x7f800000u);
    }
    return nonFinite == 0;
}

/// The render's outputs; the stats' precomputation times are the preparation's (the
/// render found everything prepared).
Rendered finish(RenderResult&& r, const RenderSettings& settings, const PreparedVolume& prepared)
{
    r.stats.bindMs = prepared.bindMs;
    r.stats.gradientMs = prepared.gradientMs;
    r.stats.skipGridMs = prepared.skipGridMs;
    // As `ibatm render`: a NaN here is a bug, never a result.
    if (!allFinite(r.image.pixels.data(), r.image.pixels.size())) throw std::logic_error("the render produced a non-finite value");
    return {std::move(r.image), r.stats, settings.tonemap};
}

/// The resolved config, converted to Python values when first asked for.
struct ResolvedConfig {
    YAML::Node node;
};

/// (hdr, stats, resolved config, tonemap settings); the Python layer makes the display
/// image from the last, and the config dict, when first asked for (tone mapping 512²
/// takes longer than the module's whole overhead may).
py::tuple toPython(Rendered&& r, double loadMs, const YAML::Node& resolved)
{
    const auto& tm = r.tonemap;
    return py::make_tuple(toArray(std::move(r.hdr)), statsDict(r.stats, loadMs), ResolvedConfig{resolved},
                          py::make_tuple(tm.brightness, tm.contrast, tm.gamma));
}

py::array_t<uint8_t> displayOf(const py::array& hdr, double brightness, double contrast, double gamma)
{
    // A render's HDR array is its Image (toArray): tone-map that, not a copy of it.
    const Image* image = imageBehind(hdr);
    std::optional<Image> converted;
    if (!image) image = &converted.emplace(fromArray(hdr, "hdr"));
    Image display;
    {
        py::gil_scoped_release release;
        display = toneMap(*image, brightness, contrast, gamma);
    }
    return toDisplayBytes(display);
}

/// The volume to render: the given one, or the config's loaded (and kept for the call).
std::shared_ptr<PyVolume> volumeFor(ConfigSource& c, const std::shared_ptr<PyVolume>& given, double& loadMs)
{
    if (given) return given;
    const auto start = std::chrono::steady_clock::now();
    Volume v;
    {
        py::gil_scoped_release release;
        v = loadConfigVolume(c);
    }
    loadMs = std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - start).count();
    return std::make_shared<PyVolume>(std::move(v));
}

py::tuple renderOne(int kind, py::handle source, const Overrides& overrides, std::shared_ptr<PyVolume> volume,
                    int threads, const std::string& dataRoot)
{
    if (threads < 0) throw UsageError("threads must be >= 0 (0 = every core), got " + std::to_string(threads));
    ConfigSource c = readConfig(ConfigKind(kind), source, overrides, dataRoot);
    std::vector<YAML::Node> resolved(1);
    std::vector<RenderSettings> settings{parseSettings(c, &resolved[0])};  // checked before the volume loads
    settings[0].threads = threads;
    double loadMs = 0;
    const std::shared_ptr<PyVolume> vol = volumeFor(c, volume, loadMs);
    Rendered r;
    {
        py::gil_scoped_release release;
        r = vol->renderPrepared(settings, resolved, [&](const std::vector<PreparedVolume>& p) {
            Volume v = p[0].volume;
            return finish(render(v, settings[0]), settings[0], p[0]);
        });
    }
    rethrowMeasureErrors(settings[0].compositing.measures);
    return toPython(std::move(r), loadMs, resolved[0]);
}

py::list renderMany(int kind, py::handle source, const Overrides& overrides, const std::vector<py::dict>& weights,
                    std::shared_ptr<PyVolume> volume, int threads, const std::string& dataRoot)
{
    if (threads < 0) throw UsageError("threads must be >= 0 (0 = every core), got " + std::to_string(threads));
    ConfigSource base = readConfig(ConfigKind(kind), source, overrides, dataRoot);
    std::vector<RenderSettings> settings;
    std::vector<YAML::Node> resolved(weights.size());
    for (size_t i = 0; i < weights.size(); ++i) {
        // Read again (a copy of the YAML would lose its lines): these weights replace the map.
        Overrides withWeights = overrides;
        withWeights.emplace_back("compositing.weights", weights[i]);
        const ConfigSource c = readConfig(ConfigKind(kind), source, withWeights, dataRoot);
        settings.push_back(parseSettings(c, &resolved[i]));
        settings.back().threads = threads;
    }
    double loadMs = 0;
    const std::shared_ptr<PyVolume> vol = volumeFor(base, volume, loadMs);
    std::vector<Rendered> out;
    if (!settings.empty()) {
        py::gil_scoped_release release;
        out = vol->renderPrepared(settings, resolved, [&](const std::vector<PreparedVolume>& p) {
            Volume v = p.back().volume;
            std::vector<RenderResult> results = renderBatch(v, settings);
            std::vector<Rendered> done;
            for (size_t i = 0; i < results.size(); ++i)
                done.push_back(finish(std::move(results[i]), settings[i], p[i]));
            return done;
        });
    }
    for (const auto& s : settings) rethrowMeasureErrors(s.compositing.measures);
    py::list list;
    for (size_t i = 0; i < out.size(); ++i) list.append(toPython(std::move(out[i]), loadMs, resolved[i]));
    return list;
}

}  // namespace

void bindRender(py::module_& m)
{
    m.def("_all_finite", [](const py::array_t<float, py::array::c_style | py::array::forcecast>& a) {
        return allFinite(a.data(), size_t(a.size()));
    });  // for tests/python/test_render.py
    py::class_<ResolvedConfig>(m, "_ResolvedConfig")
        .def("to_python", [](const ResolvedConfig& c) { return fromYaml(c.node); });
    m.def("_render", &renderOne, py::arg("kind"), py::arg("source"), py::arg("overrides"), py::arg("volume"),
          py::arg("threads"), py::arg("data_root"));
    m.def("tonemap", &displayOf, py::arg("hdr"), py::arg("brightness") = 1.0, py::arg("contrast") = 1.0,
          py::arg("gamma") = 1.0,
          "The display image (uint8 H x W x 3, the PNG's bytes) of an HDR image, by SPEC section 5's mapping "
          "clamp(contrast * (brightness * c - 0.5) + 0.5, 0, 1) ** (1 / gamma).");
    m.def("_render_batch", &renderMany, py::arg("kind"), py::arg("source"), py::arg("overrides"),
          py::arg("weights"), py::arg("volume"), py::arg("threads"), py::arg("data_root"));
}

}  // namespace ibatm::python
