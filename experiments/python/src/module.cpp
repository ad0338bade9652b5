// The extension module ibatm._ibatm; ibatm/__init__.py is its Python face (README.md).
#include "errors.h"
#include "python_measure.h"
#include "render.h"
#include "tools.h"
#include "volume.h"

namespace py = pybind11;

PYBIND11_MODULE(_ibatm, m)
{
    m.doc() = "ibatm's C++ core for Python; use the ibatm package, not this module";
    ibatm::python::bindErrors(m);
    ibatm::python::bindVolume(m);
    ibatm::python::bindPythonMeasures(m);
    ibatm::python::bindRender(m);
    ibatm::python::bindTools(m);
}
