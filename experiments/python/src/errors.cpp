#include "errors.h"

#include "core/errors.h"

#include <string>

namespace py = pybind11;

namespace ibatm::python {

namespace {

struct ErrorTypes {
    PyObject* error = nullptr;
    PyObject* config = nullptr;
    PyObject* io = nullptr;
    PyObject* value = nullptr;
    PyObject* usage = nullptr;
};
ErrorTypes gTypes;  // owned by the module for the life of the process

PyObject* addType(py::module_& m, const char* name, py::tuple bases, const char* doc)
{
    PyObject* t = PyErr_NewExceptionWithDoc((std::string("ibatm.") + name).c_str(), doc, bases.ptr(), nullptr);
    if (!t) throw py::error_already_set();
    m.add_object(name, py::handle(t));
    return t;
}

/// Raises `type(e.what())` with exit_code and `attributes` set on the instance.
template <class Fill>
void raise(PyObject* type, const Error& e, Fill fill)
{
    py::object exc = py::reinterpret_borrow<py::object>(type)(e.what());
    exc.attr("exit_code") = int(e.exitCode());
    fill(exc);
    PyErr_SetObject(type, exc.ptr());
}

}  // namespace

void bindErrors(py::module_& m)
{
    const py::object builtins = py::module_::import("builtins");
    gTypes.error = addType(m, "Error", py::make_tuple(builtins.attr("Exception")),
                           "Base of ibatm's errors; str() is the command line's message, exit_code its exit code.");
    const py::handle base(gTypes.error);
    gTypes.config = addType(m, "ConfigError", py::make_tuple(base, builtins.attr("ValueError")),
                            "A bad config value: file, line, column (0 = unknown), key (dotted) and detail.");
    gTypes.io = addType(m, "IoError", py::make_tuple(base, builtins.attr("OSError")),
                        "A file that cannot be read, does not match its description, or cannot be written: path.");
    gTypes.value = addType(m, "ValueError", py::make_tuple(base, builtins.attr("ValueError")),
                           "A value out of range that is not tied to a config key.");
    gTypes.usage = addType(m, "UsageError", py::make_tuple(base, builtins.attr("ValueError")),
                           "A malformed call (the command line's usage errors), e.g. an override without a key.");

    py::register_exception_translator([](std::exception_ptr p) {
        try {
            if (p) std::rethrow_exception(p);
        } catch (const ConfigError& e) {
            raise(gTypes.config, e, [&](py::object& x) {
                x.attr("file") = e.where().file;
                x.attr("line") = e.where().line;
                x.attr("column") = e.where().column;
                x.attr("key") = e.key();
                x.attr("detail") = e.detail();
            });
        } catch (const IoError& e) {
            raise(gTypes.io, e, [&](py::object& x) { x.attr("path") = e.path(); });
        } catch (const ValueError& e) {
            raise(gTypes.value, e, [](py::object&) {});
        } catch (const UsageError& e) {
            raise(gTypes.usage, e, [](py::object&) {});
        } catch (const Error& e) {
            raise(gTypes.error, e, [](py::object&) {});
        }
    });
}

}  // namespace ibatm::python
