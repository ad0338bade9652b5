/// @file yaml_convert.h
/// @brief Python values to YAML nodes (configs given as dicts, overrides) and back
///        (resolved configs, measure parameters).
#pragma once

#include <pybind11/pybind11.h>
#include <yaml-cpp/yaml.h>

#include <string>

namespace ibatm::python {

/// None, bool, int, float (numpy scalars too), str, os.PathLike, sequences (lists,
/// tuples, numpy arrays) and dicts with str keys. Floats keep every bit (repr).
/// @throw pybind11::type_error naming `where` (a dotted key) for anything else.
YAML::Node toYaml(pybind11::handle value, const std::string& where);

/// Flow-style YAML text of a value, as `--set KEY=VALUE` takes it.
std::string toYamlText(pybind11::handle value, const std::string& where);

/// A YAML node as Python: maps → dict, sequences → list, scalars → int, float, bool,
/// None or str (the first that parses).
pybind11::object fromYaml(const YAML::Node& node);

}  // namespace ibatm::python
