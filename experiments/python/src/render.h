/// @file render.h
/// @brief The render calls of the module (ibatm.render, ibatm.render_batch).
#pragma once

#include <pybind11/pybind11.h>

namespace ibatm::python {

void bindRender(pybind11::module_& m);

}  // namespace ibatm::python
