#include "python_measure.h"

#include "config_source.h"
#include "core/errors.h"
#include "core/param_dict.h"
#include "yaml_convert.h"

#include <pybind11/numpy.h>

#include <map>

namespace py = pybind11;

namespace ibatm::python {

namespace {

/// What ibatm.Segment shows Python: one run of a ray's samples, as numpy arrays of the
/// path's precision (float32 on the fast path, float64 on the reference path).
struct PySegment {
    py::object s, g, d, x, y, z;  ///< None unless the measure declared it needs them
    int64_t first = 0;            ///< index on the ray of the arrays' first sample
    double stepOverL = 0;         ///< Δ / L, the depth increment per sample
};

template <class Real>
py::object samples(const Real* values, int from, int to)
{
    py::array_t<Real> a(to - from);
    std::copy(values + from, values + to, a.mutable_data());
    return a;
}

template <class Real>
py::object makeSegment(const SegmentT<Real>& seg, uint32_t needs, int from)
{
    PySegment p;
    p.first = seg.first + from;
    p.stepOverL = double(seg.stepOverL);
    const py::object none = py::none();
    p.s = needs & kNeedValue ? samples(seg.s, from, seg.count) : none;
    p.g = needs & kNeedGradient ? samples(seg.g, from, seg.count) : none;
    p.d = needs & kNeedDepth ? samples(seg.d, from, seg.count) : none;
    p.x = needs & kNeedPosition ? samples(seg.x, from, seg.count) : none;
    p.y = needs & kNeedPosition ? samples(seg.y, from, seg.count) : none;
    p.z = needs & kNeedPosition ? samples(seg.z, from, seg.count) : none;
    return py::cast(std::move(p));
}

/// The registered Python classes by measure name (kept for the life of the process).
struct PythonClass {
    PyObject* cls = nullptr;
    MeasureInfo info;
};
std::map<std::string, PythonClass>& pythonClasses()
{
    static auto* classes = new std::map<std::string, PythonClass>();
    return *classes;
}

uint32_t parseNeeds(const std::string& needs, const std::string& name)
{
    uint32_t bits = 0;
    for (const char c : needs) {
        if (c == 's') bits |= kNeedValue;
        else if (c == 'g') bits |= kNeedGradient;
        else if (c == 'd') bits |= kNeedDepth;
        else if (c == 'p') bits |= kNeedPosition;
        else if (c != ' ' && c != ',')
            throw ValueError("measure " + name + ": needs may hold s (value), g (gradient), d (depth), "
                             "p (position); got \"" + needs + "\"");
    }
    return bits;
}

std::string attrString(const py::handle& cls, const char* name, const std::string& def)
{
    return py::hasattr(cls, name) ? py::str(cls.attr(name)).cast<std::string>() : def;
}

std::shared_ptr<const Measure> createPythonMeasure(const std::string& name, ParamDict& params)
{
    py::gil_scoped_acquire gil;
    const PythonClass& entry = pythonClasses().at(name);
    py::dict kwargs;
    const std::vector<std::string> keys = params.keys();
    for (const auto& key : keys) {
        params.markRead(key);
        kwargs[py::str(key)] = fromYaml(params.node()[key]);
    }
    try {
        py::object instance = py::handle(entry.cls)(**kwargs);
        return std::make_shared<PythonMeasure>(entry.info, std::move(instance));
    } catch (py::error_already_set& e) {
        throw params.error(keys.empty() ? std::string() : keys.front(),
                           "the Python measure's constructor raised " + std::string(e.what()));
    }
}

void registerMeasure(py::object cls)
{
    if (!py::hasattr(cls, "name") || !py::hasattr(cls, "step"))
        throw UsageError("a Python measure is a class with a `name` and a `step(segment, state)` method");
    const std::string name = py::str(cls.attr("name")).cast<std::string>();
    if (name.empty() || name.find_first_of(" .:=\t\n") != std::string::npos)
        throw ValueError("measure name \"" + name + "\" must be one word (it is a YAML key)");
    MeasureInfo info;
    info.name = name;
    info.description = attrString(cls, "description", "a measure written in Python");
    info.needs = parseNeeds(attrString(cls, "needs", "s"), name);
    info.state = attrString(cls, "state", "");
    MeasureRegistry& registry = moduleRegistry();
    auto& classes = pythonClasses();
    const auto known = classes.find(name);
    if (registry.contains(name) && known == classes.end())
        throw ValueError("measure \"" + name + "\" is already registered (" + registry.origin(name) +
                         "); a Python measure needs a name of its own");
    cls.inc_ref();  // kept for the life of the process, as the registry is
    if (known != classes.end()) {
        known->second = {cls.ptr(), info};  // re-registered (a notebook cell run again)
        return;
    }
    classes[name] = {cls.ptr(), info};
    registry.addFactory(info, [name](ParamDict& p) { return createPythonMeasure(name, p); }, "python");
}

}  // namespace

PythonMeasure::PythonMeasure(MeasureInfo info, py::object instance)
    : mInfo(std::move(info)), mInstance(instance.release().ptr())
{
}

PythonMeasure::~PythonMeasure()
{
    if (!Py_IsInitialized()) return;  // the interpreter has exited: nothing left to release
    py::gil_scoped_acquire gil;
    mError.reset();
    Py_XDECREF(mInstance);
}

void PythonMeasure::accumulate(const Segment& seg, float w, MeasureState& st, float* sum) const
{
    run(seg, w, st, sum);
}

void PythonMeasure::accumulate(const SegmentD& seg, double w, MeasureStateD& st, double* sum) const
{
    run(seg, w, st, sum);
}

template <class Real>
void PythonMeasure::run(const SegmentT<Real>& seg, Real w, MeasureStateT<Real>& st, Real* sum) const
{
    if (seg.count <= 0) return;
    py::gil_scoped_acquire gil;
    {
        std::lock_guard lock(mErrorMutex);
        if (mError) return;  // after an error the render finishes with δ = 0, then raises it
    }
    try {
        const py::handle self(mInstance);
        py::array_t<Real> state(4);
        std::copy(st.v, st.v + 4, state.mutable_data());
        int from = 0;
        if (seg.first == 0) {  // the ray's first sample: δ_0 = 0, the state starts here
            if (py::hasattr(self, "first")) self.attr("first")(makeSegment(seg, mInfo.needs, 0), state);
            from = 1;
        }
        if (seg.count > from) {
            const py::object out = self.attr("step")(makeSegment(seg, mInfo.needs, from), state);
            const auto delta = py::array_t<Real, py::array::c_style | py::array::forcecast>::ensure(out);
            if (!delta || delta.ndim() != 1 || delta.size() != seg.count - from) {
                PyErr_Clear();
                PyErr_SetString(PyExc_ValueError, (mInfo.name + ".step must return one δ per sample of the segment (" +
                                                   std::to_string(seg.count - from) + " numbers)").c_str());
                throw py::error_already_set();
            }
            const Real* d = delta.data();
            for (int i = from; i < seg.count; ++i) sum[i] += w * d[i - from];
        }
        std::copy(state.data(), state.data() + 4, st.v);
    } catch (py::error_already_set& e) {
        std::lock_guard lock(mErrorMutex);
        if (!mError) mError = std::move(e);
    }
}

void PythonMeasure::rethrowError() const
{
    std::lock_guard lock(mErrorMutex);
    if (!mError) return;
    py::error_already_set e = std::move(*mError);
    mError.reset();
    throw e;
}

void rethrowMeasureErrors(const std::vector<ActiveMeasure>& measures)
{
    for (const auto& m : measures)
        if (const auto* p = dynamic_cast<const PythonMeasure*>(m.measure.get())) p->rethrowError();
}

std::optional<MeasureInfo> pythonMeasureInfo(const std::string& name)
{
    const auto it = pythonClasses().find(name);
    if (it == pythonClasses().end()) return std::nullopt;
    return it->second.info;
}

void bindPythonMeasures(py::module_& m)
{
    py::class_<PySegment>(m, "Segment", "Consecutive samples of one ray, handed to a Python measure's first/step.")
        .def_readonly("s", &PySegment::s, "values s in [0, 1] (needs 's')")
        .def_readonly("g", &PySegment::g, "normalised gradient magnitudes (needs 'g')")
        .def_readonly("d", &PySegment::d, "depths along the ray / L (needs 'd')")
        .def_readonly("x", &PySegment::x, "box-local index positions (needs 'p')")
        .def_readonly("y", &PySegment::y)
        .def_readonly("z", &PySegment::z)
        .def_readonly("first", &PySegment::first, "index on the ray of the arrays' first sample")
        .def_readonly("step_over_l", &PySegment::stepOverL, "the depth increment per sample")
        .def("__len__", [](const PySegment& s) {
            for (const py::object* a : {&s.s, &s.g, &s.d, &s.x})
                if (!a->is_none()) return py::len(*a);
            return size_t(0);
        });
    m.def("register_measure", &registerMeasure, py::arg("cls"),
          "Registers a measure class written in Python (see ibatm.register_measure's documentation).");
}

}  // namespace ibatm::python
