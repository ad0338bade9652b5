/// @file errors.h
/// @brief ibatm's errors (core/errors.h) as Python exceptions with the same message.
///
/// ibatm.Error is the base; ConfigError (also a ValueError) carries file, line, column,
/// key and detail; IoError (also an OSError) carries path; ValueError and UsageError
/// (also ValueErrors) carry the message. Every one has exit_code, the command line's.
#pragma once

#include <pybind11/pybind11.h>

namespace ibatm::python {

/// Adds the exception classes to the module and translates ibatm's errors into them.
void bindErrors(pybind11::module_& m);

}  // namespace ibatm::python
