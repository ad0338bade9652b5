// ibatm.measures, ibatm.compare, ibatm.run, ibatm.read_image, ibatm.write_image: the
// command line's other sub-commands as functions.
#include "tools.h"

#include "config_source.h"
#include "core/image_io.h"
#include "core/image_metrics.h"
#include "experiments/experiment_runner.h"
#include "images.h"
#include "python_measure.h"
#include "yaml_convert.h"

#include <pybind11/stl.h>
#include <pybind11/stl/filesystem.h>

#include <filesystem>

namespace py = pybind11;

namespace ibatm::python {

namespace {

py::list measures()
{
    const MeasureRegistry& registry = moduleRegistry();
    py::list out;
    for (const auto& name : registry.names()) {
        const MeasureInfo info = pythonMeasureInfo(name).value_or(registry.info(name));
        std::string reads;
        if (info.needs & kNeedValue) reads += "s";
        if (info.needs & kNeedGradient) reads += "g";
        if (info.needs & kNeedDepth) reads += "d";
        if (info.needs & kNeedPosition) reads += "p";
        py::dict d;
        d["name"] = name;
        d["description"] = info.description;
        d["needs"] = reads;
        d["state"] = info.state;
        d["origin"] = registry.origin(name);
        out.append(d);
    }
    return out;
}

/// An image argument: a path (read as `ibatm compare` reads it) or an array.
Image imageOf(py::handle value, const char* what)
{
    const py::module_ os = py::module_::import("os");
    if (py::isinstance<py::str>(value) || py::isinstance(value, os.attr("PathLike"))) {
        const std::string path = os.attr("fspath")(value).cast<std::string>();
        py::gil_scoped_release release;
        return readImage(path);
    }
    const py::array array = py::array::ensure(value);
    if (!array) throw py::type_error(std::string(what) + ": expected a path or an image array");
    return fromArray(array, what);
}

py::dict compare(py::handle reference, py::handle test, double peak)
{
    const Image ref = imageOf(reference, "reference");
    const Image tst = imageOf(test, "test");
    ImageMetrics m;
    {
        py::gil_scoped_release release;
        m = computeImageMetrics(ref, tst, peak);
    }
    py::dict d;  // the keys of `ibatm compare --json`, plus the peak and the FLIP map
    d["mse"] = m.mse;
    d["rmse"] = m.rmse;
    d["max_abs_error"] = m.maxAbsError;
    d["psnr"] = m.psnr;  // +inf for identical images
    d["ssim"] = m.ssim;
    d["ms_ssim"] = m.msSsim ? py::object(py::float_(*m.msSsim)) : py::object(py::none());
    d["flip"] = m.flip;
    d["peak"] = m.peak;
    d["flip_error_map"] = toArray(std::move(m.flipErrorMap));
    return d;
}

py::dict run(const std::string& experiment, const std::vector<std::pair<std::string, py::object>>& overrides,
             const std::string& only, int jobs, const std::string& dataRoot, const std::string& outRoot, bool force,
             bool plots)
{
    RunOptions o;
    o.experimentFile = experiment;
    // As `ibatm run --set KEY=VALUE`: the value is YAML text.
    for (const auto& [key, value] : overrides)
        o.overrides.push_back(key + "=" + toYamlText(value, key));
    o.only = only;
    if (jobs < 1) throw UsageError("jobs must be at least 1, got " + std::to_string(jobs));
    o.jobs = jobs;
    o.dataRoot = dataRoot;
    o.outRoot = outRoot;
    o.force = force;
    o.plots = plots;
    RunSummary s;
    {
        py::gil_scoped_release release;
        s = runExperiment(o);
    }
    py::dict d;
    d["out_dir"] = s.outDir;
    d["rendered"] = s.rendered;
    d["copied"] = s.copied;
    d["skipped"] = s.skipped;
    d["failed"] = s.failed;
    d["failures"] = s.failures;
    d["notes"] = s.notes;
    return d;
}

}  // namespace

void bindTools(py::module_& m)
{
    m.def("_measures", &measures);
    m.def("load_plugin", [](const std::filesystem::path& path) { return loadPlugin(path.string()); },
          py::arg("path"),
          "Loads a measure plugin (a .so built against ibatm's plugin API, see measures/README.md), as "
          "`ibatm measures --plugin FILE` does; its measures are then usable by every render. Returns the "
          "names it added (none when the file was loaded before). Raises ibatm.IoError naming the file.");
    m.def("_compare", &compare, py::arg("reference"), py::arg("test"), py::arg("peak"));
    m.def("_run", &run, py::arg("experiment"), py::arg("overrides"), py::arg("only"), py::arg("jobs"),
          py::arg("data_root"), py::arg("out_root"), py::arg("force"), py::arg("plots"));
    m.def(
        "read_image",
        [](const std::filesystem::path& path) {
            Image img;
            {
                py::gil_scoped_release release;
                img = readImage(path.string());
            }
            return toArray(std::move(img));
        },
        py::arg("path"),
        "Reads any image OpenImageIO reads as float32 H x W x C (8-bit files as value / 255), as ibatm compare does.");
    m.def(
        "write_image",
        [](const std::filesystem::path& path, py::array array) {
            const Image img = fromArray(array, "image");
            py::gil_scoped_release release;
            writeImageAtomic(img, path.string());
        },
        py::arg("path"), py::arg("image"),
        "Writes an .exr (32-bit float) or .png (8-bit, round(clamp(v, 0, 1) * 255)) as ibatm render does; "
        "uint8 arrays are value / 255.");
}

}  // namespace ibatm::python
