#include "volume.h"

#include "config_source.h"
#include "core/errors.h"
#include "core/param_dict.h"
#include "voxel_view.h"

#include <pybind11/numpy.h>
#include <pybind11/stl.h>

#include <chrono>
#include <cmath>
#include <cstring>
#include <optional>

namespace py = pybind11;

namespace ibatm::python {

namespace {

double msSince(std::chrono::steady_clock::time_point start)
{
    return std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - start).count();
}

}  // namespace

bool PyVolume::needsWork(const std::vector<RenderSettings>& settings) const
{
    for (const auto& s : settings) {
        const bool gradients = (requiredInputs(s) & kNeedGradient) != 0;
        if (gradients && !mVolume.hasGradients()) return true;
        const bool skipping = s.skipping && s.precision == Precision::Float;
        if (skipping && (!mVolume.macro || (mVolume.hasGradients() && !mMacroWithGradients))) return true;
    }
    return false;
}

void PyVolume::compute(const RenderSettings& settings, PreparedVolume& prepared)
{
    if ((requiredInputs(settings) & kNeedGradient) && !mVolume.hasGradients()) {
        const auto start = std::chrono::steady_clock::now();
        mVolume.computeGradients();
        prepared.gradientMs += msSince(start);
    }
    if (settings.skipping && settings.precision == Precision::Float &&
        (!mVolume.macro || (mVolume.hasGradients() && !mMacroWithGradients))) {
        const auto start = std::chrono::steady_clock::now();
        mVolume.buildMacroGrid();
        mMacroWithGradients = mVolume.hasGradients();
        prepared.skipGridMs += msSince(start);
    }
}

void PyVolume::bind(RenderSettings& settings, const YAML::Node& resolved, PreparedVolume& prepared)
{
    const auto start = std::chrono::steady_clock::now();
    mBound.bind(mVolume, settings, [&](const std::string& name) {
        const YAML::Node params = resolved["compositing"]["measures"][name];
        if (!params) return std::string();
        YAML::Emitter out;
        out << params;
        return std::string(out.c_str());
    });
    prepared.bindMs = msSince(start);
    prepared.volume = mVolume;
}

void PyVolume::precompute()
{
    std::unique_lock lock(mMutex);
    mVolume.computeGradients();
    mVolume.buildMacroGrid();
    mMacroWithGradients = true;
}

namespace {

/// The voxel type of a numpy dtype, or nothing for the types ibatm does not sample.
std::optional<VoxelType> voxelTypeOf(const py::dtype& dt)
{
    const char kind = dt.kind();
    const auto size = dt.itemsize();
    if (kind == 'u' && size == 1) return VoxelType::UInt8;
    if (kind == 'u' && size == 2) return VoxelType::UInt16;
    if (kind == 'i' && size == 2) return VoxelType::Int16;
    if (kind == 'f' && size == 4) return VoxelType::Float32;
    if (kind == 'f' && size == 8) return VoxelType::Float64;
    return std::nullopt;
}

template <class T>
void copyVoxels(const py::array& array, RawGrid& grid)
{
    // C order and host byte order; a copy only when the array is not so already.
    const auto c = py::array_t<T, py::array::c_style | py::array::forcecast>::ensure(array);
    if (!c) throw py::type_error("cannot read the array's voxels as " + std::string(voxelTypeName(grid.type)));
    grid.data.resize(grid.voxelCount() * sizeof(T));
    std::memcpy(grid.data.data(), c.data(), grid.voxelCount() * sizeof(T));
}

void copyVoxels(const py::array& array, RawGrid& grid)
{
    switch (grid.type) {
    case VoxelType::UInt8: copyVoxels<uint8_t>(array, grid); break;
    case VoxelType::UInt16: copyVoxels<uint16_t>(array, grid); break;
    case VoxelType::Int16: copyVoxels<int16_t>(array, grid); break;
    case VoxelType::Float32: copyVoxels<float>(array, grid); break;
    case VoxelType::Float64: copyVoxels<double>(array, grid); break;
    }
}

std::optional<std::array<double, 2>> checkedWindow(const std::optional<std::array<double, 2>>& w)
{
    if (w && !((*w)[0] < (*w)[1])) throw ValueError("window: expected [lo, hi] with lo < hi");
    return w;
}

std::shared_ptr<PyVolume> fromArray(py::array array, std::optional<std::array<double, 3>> spacing,
                                    std::optional<std::array<double, 3>> origin,
                                    std::optional<std::array<double, 2>> window, const std::string& axes,
                                    std::optional<bool> copy)
{
    if (axes != "zyx" && axes != "xyz") throw UsageError("axes must be \"zyx\" or \"xyz\", got \"" + axes + "\"");
    if (array.ndim() != 3) throw ValueError("a volume is a 3-d array; got " + std::to_string(array.ndim()) + " dimensions");
    if (axes == "xyz") array = py::array::ensure(array.attr("transpose")(2, 1, 0));  // a view, [z, y, x]
    const auto type = voxelTypeOf(array.dtype());
    if (!type)
        throw ValueError("voxels of dtype " + py::str(array.dtype()).cast<std::string>() +
                         " cannot be rendered; expected one of " + joinNames(voxelTypeNames()) +
                         " (convert with array.astype(...))");
    RawGrid grid;
    grid.type = *type;
    grid.dims = {array.shape(2), array.shape(1), array.shape(0)};
    for (int a = 0; a < 3; ++a)
        if (grid.dims[a] < 1) throw ValueError("a volume needs at least one voxel along each axis");
    if (spacing) {
        for (double s : *spacing)
            if (!(s > 0) || !std::isfinite(s)) throw ValueError("spacing: expected 3 positive numbers");
        grid.spacing = *spacing;
    }
    if (origin) grid.origin = *origin;
    const std::string whyCopy = whyNotViewable(array);
    if (copy == false && !whyCopy.empty())
        throw ValueError("copy=False, but the array cannot be used without a copy: " + whyCopy);
    if (whyCopy.empty() && copy != true) grid.data = viewVoxels(array);
    else copyVoxels(array, grid);
    const std::string source = std::string(grid.data.isView() ? "numpy array (view) " : "numpy array ") +
                               voxelTypeName(grid.type) + " " +
                               std::to_string(grid.dims[0]) + "x" + std::to_string(grid.dims[1]) + "x" +
                               std::to_string(grid.dims[2]);
    std::shared_ptr<PyVolume> result;
    {
        py::gil_scoped_release release;  // normalising a large volume takes a while
        Volume v;
        v.dense = std::make_shared<DenseField>(std::make_shared<const RawGrid>(std::move(grid)), checkedWindow(window));
        v.dense->setSource(source, "");
        result = std::make_shared<PyVolume>(std::move(v));
    }
    return result;
}

/// Volume.load: the `volume` section of a config, given as keyword arguments.
std::shared_ptr<PyVolume> loadFromKeys(py::dict keys, const std::string& dataRoot)
{
    py::dict config;
    config["volume"] = keys;
    ConfigSource c = readConfig(ConfigKind::Map, config, {}, dataRoot);
    c.origin->file = "<Volume.load>";
    Volume v;
    {
        py::gil_scoped_release release;
        v = loadConfigVolume(c);
    }
    return std::make_shared<PyVolume>(std::move(v));
}

py::tuple triple(const std::array<double, 3>& a) { return py::make_tuple(a[0], a[1], a[2]); }

}  // namespace

void bindVolume(py::module_& m)
{
    py::class_<PyVolume, std::shared_ptr<PyVolume>>(m, "Volume", R"(A volume to render, loaded and precomputed once.

Volume(array, spacing=None, origin=None, window=None, axes="zyx") takes a 3-d numpy
array of uint8, uint16, int16, float32 or float64 voxels. With axes="zyx" (the
default) array[z, y, x] is voxel (x, y, z), as numpy.fromfile(raw).reshape(nz, ny, nx)
gives a raw file; with axes="xyz" array[x, y, z] is. Any memory order and byte order
is accepted. window is [lo, hi] of the values mapped to [0, 1] (default: the finite
data range).

copy=None uses the array's memory as it is (is_view: the Volume keeps the array alive)
when its voxels are contiguous with x fastest, in host byte order, aligned, and the 16
bytes after the last one are readable (same memory page, or inside the buffer the
array is part of); else it copies. copy=True always copies, copy=False raises
ibatm.ValueError saying why it cannot view. A view reads the array's memory: written
to afterwards, later renders sample the new voxels where they read the voxels, but the
window, gradients and macro cells stay those of the old ones (a render that needs
gradients samples the precomputed values instead). Make a new Volume (cheap, no copy)
after changing the voxels, or pass copy=True.

Gradients, macro cells and bound measures are computed by the first render that needs
them and kept for the next ones; renders from several threads may share a Volume.)")
        .def(py::init(&fromArray), py::arg("array"), py::kw_only(), py::arg("spacing") = py::none(),
             py::arg("origin") = py::none(), py::arg("window") = py::none(), py::arg("axes") = "zyx",
             py::arg("copy") = py::none())
        .def_static("_load", &loadFromKeys, py::arg("keys"), py::arg("data_root") = "")
        .def_static(
            "_from_config",
            [](int kind, py::handle source, std::vector<std::pair<std::string, py::object>> overrides,
               const std::string& dataRoot) {
                ConfigSource c = readConfig(ConfigKind(kind), source, overrides, dataRoot);
                Volume v;
                {
                    py::gil_scoped_release release;
                    v = loadConfigVolume(c);
                }
                return std::make_shared<PyVolume>(std::move(v));
            },
            py::arg("kind"), py::arg("source"), py::arg("overrides"), py::arg("data_root") = "")
        .def(
            "precompute",
            [](PyVolume& v) {
                py::gil_scoped_release release;
                v.precompute();
            },
            "Computes the gradients and macro cells now (renders otherwise do it when first needed).")
        .def_property_readonly("dims", [](const PyVolume& v) {
            const auto& d = v.volume().geometry().dims;
            return py::make_tuple(d[0], d[1], d[2]);
        }, "Voxels along x, y, z.")
        .def_property_readonly("spacing", [](const PyVolume& v) { return triple(v.volume().geometry().spacing); })
        .def_property_readonly("origin", [](const PyVolume& v) { return triple(v.volume().geometry().origin); })
        .def_property_readonly("window", [](const PyVolume& v) {
            return py::make_tuple(v.volume().stats().windowLo, v.volume().stats().windowHi);
        }, "The [lo, hi] mapped to [0, 1].")
        .def_property_readonly("data_range", [](const PyVolume& v) {
            return py::make_tuple(v.volume().stats().dataMin, v.volume().stats().dataMax);
        }, "The finite data range.")
        .def_property_readonly("non_finite", [](const PyVolume& v) { return v.volume().stats().nonFinite; })
        .def_property_readonly("dtype", [](const PyVolume& v) -> py::object {
            if (!v.volume().dense) return py::none();
            return py::str(voxelTypeName(v.volume().dense->raw().type));
        }, "The voxel type (None for an OpenVDB volume).")
        .def_property_readonly("source", [](const PyVolume& v) { return v.volume().stats().source; })
        .def_property_readonly("checksum", [](const PyVolume& v) { return v.volume().stats().checksum; })
        .def_property_readonly("is_view", [](const PyVolume& v) {
            return v.volume().dense && v.volume().dense->raw().data.isView();
        }, "True when the voxels are a numpy array's memory (kept alive), not a copy.")
        .def_property_readonly("has_gradients", [](const PyVolume& v) { return v.volume().hasGradients(); })
        .def("__repr__", [](const PyVolume& v) {
            const auto& d = v.volume().geometry().dims;
            return "<ibatm.Volume " + v.volume().stats().source + ", " + std::to_string(d[0]) + "x" +
                   std::to_string(d[1]) + "x" + std::to_string(d[2]) + ">";
        });
}

}  // namespace ibatm::python
