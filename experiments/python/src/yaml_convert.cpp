#include "yaml_convert.h"

#include <cmath>

namespace py = pybind11;

namespace ibatm::python {

namespace {

std::string floatText(double v)
{
    if (std::isnan(v)) return ".nan";
    if (std::isinf(v)) return v > 0 ? ".inf" : "-.inf";
    return py::repr(py::float_(v)).cast<std::string>();  // the shortest text that round-trips
}

}  // namespace

YAML::Node toYaml(py::handle value, const std::string& where)
{
    if (value.is_none()) return YAML::Node(YAML::NodeType::Null);
    if (PyBool_Check(value.ptr())) return YAML::Node(value.cast<bool>() ? "true" : "false");
    if (PyLong_Check(value.ptr())) return YAML::Node(py::str(value).cast<std::string>());
    if (PyFloat_Check(value.ptr())) return YAML::Node(floatText(value.cast<double>()));
    if (py::isinstance<py::str>(value)) return YAML::Node(value.cast<std::string>());
    const py::module_ os = py::module_::import("os");
    if (py::isinstance(value, os.attr("PathLike"))) return YAML::Node(os.attr("fspath")(value).cast<std::string>());
    const py::module_ np = py::module_::import("numpy");
    if (py::isinstance(value, np.attr("generic"))) return toYaml(value.attr("item")(), where);  // numpy scalar
    if (py::isinstance(value, np.attr("ndarray"))) return toYaml(value.attr("tolist")(), where);
    if (py::isinstance<py::dict>(value)) {
        YAML::Node map(YAML::NodeType::Map);
        for (const auto& [k, v] : value.cast<py::dict>()) {
            if (!py::isinstance<py::str>(k))
                throw py::type_error((where.empty() ? std::string("config") : where) + ": keys must be str, got " +
                                     py::repr(k).cast<std::string>());
            const std::string key = k.cast<std::string>();
            map[key] = toYaml(v, where.empty() ? key : where + "." + key);
        }
        return map;
    }
    if (py::isinstance<py::list>(value) || py::isinstance<py::tuple>(value)) {
        YAML::Node seq(YAML::NodeType::Sequence);
        for (const auto& v : value) seq.push_back(toYaml(v, where));
        seq.SetStyle(YAML::EmitterStyle::Flow);
        return seq;
    }
    throw py::type_error((where.empty() ? std::string("config") : where) + ": cannot be given as YAML: " +
                         py::repr(value).cast<std::string>());
}

std::string toYamlText(py::handle value, const std::string& where)
{
    YAML::Emitter out;
    out << YAML::Flow << toYaml(value, where);
    return out.c_str();
}

py::object fromYaml(const YAML::Node& node)
{
    switch (node.Type()) {
    case YAML::NodeType::Map: {
        py::dict d;
        for (const auto& kv : node) d[py::str(kv.first.as<std::string>())] = fromYaml(kv.second);
        return d;
    }
    case YAML::NodeType::Sequence: {
        py::list l;
        for (const auto& v : node) l.append(fromYaml(v));
        return l;
    }
    case YAML::NodeType::Scalar: {
        if (node.Tag() == "!") return py::str(node.Scalar());  // quoted in the file
        long long i = 0;
        if (YAML::convert<long long>::decode(node, i)) return py::int_(i);
        double x = 0;
        if (YAML::convert<double>::decode(node, x)) return py::float_(x);
        bool b = false;
        if (YAML::convert<bool>::decode(node, b)) return py::bool_(b);
        return py::str(node.Scalar());
    }
    default: return py::none();
    }
}

}  // namespace ibatm::python
