/// @file python_measure.h
/// @brief Importance measures written in Python, for prototyping (the slow path).
///
/// A Python class registered with ibatm.register_measure() becomes a measure of the
/// module's registry: the kernel hands it each segment of up to 64 samples as numpy
/// arrays and takes back the segment's δ (see README.md, "A measure in Python"). Every
/// segment takes the GIL, so renders with a Python measure run on one core at a time
/// and far slower than a built-in; a measure worth keeping is then written in C++
/// (measures/README.md).
#pragma once

#include "core/measure.h"
#include "core/render_settings.h"

#include <pybind11/pybind11.h>

#include <memory>
#include <mutex>
#include <optional>
#include <vector>

namespace ibatm::python {

class PythonMeasure final : public Measure {
public:
    PythonMeasure(MeasureInfo info, pybind11::object instance);
    ~PythonMeasure() override;

    const MeasureInfo& info() const override { return mInfo; }
    void accumulate(const Segment& seg, float w, MeasureState& st, float* sum) const override;
    void accumulate(const SegmentD& seg, double w, MeasureStateD& st, double* sum) const override;

    /// Raises (with the GIL held) the first Python exception a `first` or `step` raised
    /// during the render, if any, and clears it.
    void rethrowError() const;

private:
    template <class Real>
    void run(const SegmentT<Real>& seg, Real w, MeasureStateT<Real>& st, Real* sum) const;

    MeasureInfo mInfo;
    PyObject* mInstance;  // owned; released with the GIL held
    mutable std::mutex mErrorMutex;
    mutable std::optional<pybind11::error_already_set> mError;
};

/// Raises the first error of each Python measure among `measures` (after a render).
void rethrowMeasureErrors(const std::vector<ActiveMeasure>& measures);

/// The info of the Python class registered under `name` now (a class registered again
/// replaces the first), or nothing for a measure that is not Python's.
std::optional<MeasureInfo> pythonMeasureInfo(const std::string& name);

void bindPythonMeasures(pybind11::module_& m);

}  // namespace ibatm::python
