/// @file tools.h
/// @brief The command line's other sub-commands as module functions (measures, compare,
///        run) and image files to and from numpy.
#pragma once

#include <pybind11/pybind11.h>

namespace ibatm::python {

void bindTools(pybind11::module_& m);

}  // namespace ibatm::python
